# SPDX-License-Identifier: MIT
# Fuzz targets (STYLE.md 7): each tests/fuzz/fuzz_<t>.c is
#  - always: a replay executable fuzz_<t> and a ctest `fuzz_<t>_replay` that runs every file of
#    tests/fuzz/corpus/<t>/ (plus the big generated inputs for the text readers);
#  - with -DEMGSS_FUZZ=ON and clang: a libFuzzer binary fuzz_<t>_libfuzzer built with
#    -fsanitize=fuzzer,address,undefined over an instrumented copy of the library
#    (tools/run_fuzz.sh drives them).
# Also builds tools/soak.c (the 24-simulated-hour soak; an executable, not a ctest test).
option(EMGSS_FUZZ "build libFuzzer targets (clang only)" OFF)

set(EMGSS_FUZZ_DIR ${CMAKE_CURRENT_LIST_DIR})
set(EMGSS_FUZZ_TARGETS delim sto manifest model_file cfg)
# targets that also replay the generated 1 MB-line / 10^6-column inputs
set(EMGSS_FUZZ_GENERATED delim sto manifest model_file)

if(TARGET emgss_io AND TARGET emgss_offline)
  foreach(t ${EMGSS_FUZZ_TARGETS})
    add_executable(fuzz_${t} ${EMGSS_FUZZ_DIR}/fuzz_${t}.c)
    target_link_libraries(fuzz_${t} PRIVATE emgss_testcommon emgss_io emgss_offline emgss_core)
    target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/common)
    target_compile_options(fuzz_${t} PRIVATE ${EMGSS_WARNINGS})
    target_compile_definitions(fuzz_${t} PRIVATE _POSIX_C_SOURCE=200809L)
    set(gen "")
    if(t IN_LIST EMGSS_FUZZ_GENERATED)
      set(gen --generated)
    endif()
    add_test(NAME fuzz_${t}_replay COMMAND fuzz_${t} ${gen} ${EMGSS_FUZZ_DIR}/corpus/${t})
    set_tests_properties(fuzz_${t}_replay PROPERTIES TIMEOUT 300 LABELS fuzz)
  endforeach()

  if(EMGSS_FUZZ)
    if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
      message(FATAL_ERROR "EMGSS_FUZZ=ON needs clang (CC=clang)")
    endif()
    set(EMGSS_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
        -fno-omit-frame-pointer -g -O1)
    # one instrumented copy of everything the targets reach (core + io + offline)
    add_library(emgss_fuzzlib STATIC ${EMGSS_CORE_SOURCES} ${EMGSS_IO_SOURCES} ${EMGSS_OFFLINE_SOURCES}
                ${CMAKE_CURRENT_SOURCE_DIR}/common/ref.c)
    target_include_directories(emgss_fuzzlib PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include
                               ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/common)
    target_compile_definitions(emgss_fuzzlib PUBLIC EMGSS_REF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden/ref"
                               EMGSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EMGSS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    target_compile_options(emgss_fuzzlib PRIVATE ${EMGSS_FUZZ_FLAGS})
    if(EMGSS_LIBM)
      target_link_libraries(emgss_fuzzlib PUBLIC ${EMGSS_LIBM})
    endif()
    foreach(t ${EMGSS_FUZZ_TARGETS})
      add_executable(fuzz_${t}_libfuzzer ${EMGSS_FUZZ_DIR}/fuzz_${t}.c)
      target_compile_definitions(fuzz_${t}_libfuzzer PRIVATE EMGSS_LIBFUZZER=1 _POSIX_C_SOURCE=200809L)
      target_compile_options(fuzz_${t}_libfuzzer PRIVATE ${EMGSS_FUZZ_FLAGS} ${EMGSS_WARNINGS})
      target_link_libraries(fuzz_${t}_libfuzzer PRIVATE emgss_fuzzlib)
      target_link_options(fuzz_${t}_libfuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    endforeach()
  endif()

  # the soak: tools/soak.c (run by hand or by tools/run_soak; prints per-hour figures)
  if(EXISTS ${PROJECT_SOURCE_DIR}/tools/soak.c)
    add_executable(emgss_soak ${PROJECT_SOURCE_DIR}/tools/soak.c)
    target_link_libraries(emgss_soak PRIVATE emgss_testcommon emgss_offline emgss_core)
    target_include_directories(emgss_soak PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/common)
    target_compile_options(emgss_soak PRIVATE ${EMGSS_WARNINGS})
  endif()
endif()
