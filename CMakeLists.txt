# SPDX-License-Identifier: MIT
# emgss: joint angles from surface EMG with a Hill-model state-space UKF.
cmake_minimum_required(VERSION 3.16)
project(emgss VERSION 0.1.0 DESCRIPTION "sEMG state-space joint-angle estimation" LANGUAGES C)

option(EMGSS_REAL_FLOAT  "emgss_real is float (firmware) instead of double" OFF)
option(EMGSS_BUILD_CLI   "build the emgss_io library and the emgss command-line tool" ON)
option(EMGSS_BUILD_TESTS "build the test suite (ctest)" ON)
option(EMGSS_BUILD_BENCH "build the benchmarks in bench/ (not run by ctest)" ON)
option(EMGSS_SANITIZE    "build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(EMGSS_WERROR      "treat warnings as errors" ON)
option(EMGSS_FILTER_DESIGN "emgss_est_init designs the filters (OFF: the cfg carries them, export-c)" ON)
option(EMGSS_FULL_CFG_CHECK "emgss_est_init checks every value (OFF: firmware, the structure and export-c's seal)" ON)
set(EMGSS_UKF_MAX_N 12 CACHE STRING "UKF state capacity")
set(EMGSS_UKF_MAX_M 32 CACHE STRING "UKF measurement capacity")
set(EMGSS_MAX_CH 16 CACHE STRING "estimator capacity: EMG channels (1..16)")
set(EMGSS_MAX_JOINTS 4 CACHE STRING "estimator capacity: joints (1..4)")
set(EMGSS_RIDGE_MAX 256 CACHE STRING "ridge read-out capacity: linear weights per joint (>= 1)")
set(EMGSS_RIDGE_QMAX 256 CACHE STRING "ridge read-out capacity: quadratic weights per joint (>= 1)")
set(EMGSS_KREAD_MAX_K 64 CACHE STRING "kernel read-out capacity: prototypes (0 = none)")
set(EMGSS_KREAD_MAX_DIM 128 CACHE STRING "kernel read-out capacity: inputs, lags x channels x features (0 = none)")
set(EMGSS_MAX_PAIRS 32 CACHE STRING "estimator capacity: muscle-joint pairs of the joint model (1..32)")
set(EMGSS_WC_TABLE_MAX 128 CACHE STRING "estimator capacity: values of the exported WC matrix (>= 1; 110 for the 10 ms frame at 2 kHz)")
if(NOT EMGSS_FILTER_DESIGN AND NOT CMAKE_CROSSCOMPILING AND (EMGSS_BUILD_CLI OR EMGSS_BUILD_TESTS))
  message(FATAL_ERROR "EMGSS_FILTER_DESIGN=OFF is for a firmware library: the CLI (calibration) and the tests "
          "design filters at init; configure with -DEMGSS_BUILD_CLI=OFF -DEMGSS_BUILD_TESTS=OFF")
endif()
if(NOT EMGSS_FULL_CFG_CHECK AND NOT CMAKE_CROSSCOMPILING AND (EMGSS_BUILD_CLI OR EMGSS_BUILD_TESTS))
  message(FATAL_ERROR "EMGSS_FULL_CFG_CHECK=OFF is for a firmware library: the CLI and the tests run the full "
          "check; configure with -DEMGSS_BUILD_CLI=OFF -DEMGSS_BUILD_TESTS=OFF")
endif()
foreach(cap_ EMGSS_UKF_MAX_N EMGSS_UKF_MAX_M EMGSS_MAX_CH EMGSS_MAX_JOINTS EMGSS_RIDGE_MAX EMGSS_RIDGE_QMAX EMGSS_MAX_PAIRS
        EMGSS_WC_TABLE_MAX)
  if(NOT ${cap_} MATCHES "^[1-9][0-9]*$")
    message(FATAL_ERROR "${cap_} = '${${cap_}}': expected a positive integer")
  endif()
endforeach()
foreach(cap_ EMGSS_KREAD_MAX_K EMGSS_KREAD_MAX_DIM)
  if(NOT ${cap_} MATCHES "^[0-9]+$" OR ${cap_} GREATER 255)
    message(FATAL_ERROR "${cap_} = '${${cap_}}': expected an integer 0..255")
  endif()
endforeach()
if(EMGSS_MAX_CH GREATER 16 OR EMGSS_MAX_JOINTS GREATER 4 OR EMGSS_MAX_PAIRS GREATER 32)
  message(FATAL_ERROR "EMGSS_MAX_CH <= 16, EMGSS_MAX_JOINTS <= 4 and EMGSS_MAX_PAIRS <= 32 (the joint model's capacities, dynamics.h)")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()

include(GNUInstallDirs)

# Warnings: STYLE.md section 7. -Wdouble-promotion / -Wfloat-conversion matter for the
# float build: a Cortex-M4F emulates double in software.
set(EMGSS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wvla -Wstrict-prototypes
    -Wmissing-prototypes -Wcast-align -Wdouble-promotion -Wfloat-conversion)
if(EMGSS_WERROR)
  list(APPEND EMGSS_WARNINGS -Werror)
endif()
if(EMGSS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# FP contraction off: no fused multiply-add unless the source writes one, so the golden
# vectors (scipy, pywt, filterpy) are met bit for bit on every target (gcc defaults to
# -ffp-contract=fast in GNU mode, clang >= 14 to "on"; the Cortex-M4F has VFMA). Public on
# the libraries, so that the tests, the tools and an installed package's consumers (CMake
# INTERFACE_COMPILE_OPTIONS; pkg-config Cflags) compile the headers' code the same way. The
# generator expression is evaluated with the consumer's compiler.
set(EMGSS_FP_FLAGS
  "$<$<OR:$<COMPILE_LANG_AND_ID:C,GNU,Clang,AppleClang>,$<COMPILE_LANG_AND_ID:CXX,GNU,Clang,AppleClang>>:-ffp-contract=off>")

# libm by name, not by absolute path, so the exported package is relocatable (on systems
# where the maths are in libc, nothing is linked).
include(CheckLibraryExists)
check_library_exists(m sqrt "" EMGSS_HAVE_LIBM)

set(EMGSS_REAL_IS_FLOAT ${EMGSS_REAL_FLOAT})
configure_file(include/emgss/emgss_config.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/emgss/emgss_config.h @ONLY)

# ---- emgss_core: libc + libm only, no heap, no stdio (firmware links this) ----
file(GLOB EMGSS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c ${CMAKE_CURRENT_SOURCE_DIR}/src/internal/*.c)
add_library(emgss_core ${EMGSS_CORE_SOURCES})
target_include_directories(emgss_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(emgss_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(emgss_core PRIVATE ${EMGSS_WARNINGS} PUBLIC ${EMGSS_FP_FLAGS})
if(EMGSS_HAVE_LIBM)
  target_link_libraries(emgss_core PUBLIC m)
endif()
set_target_properties(emgss_core PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
  POSITION_INDEPENDENT_CODE ON EXPORT_NAME emgss_core)
add_library(emgss::emgss_core ALIAS emgss_core)

# The shared flavour of the core (the static one above is what firmware and tools link).
if(NOT CMAKE_CROSSCOMPILING)
  add_library(emgss_core_shared SHARED ${EMGSS_CORE_SOURCES})
  target_include_directories(emgss_core_shared PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(emgss_core_shared PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(emgss_core_shared PRIVATE ${EMGSS_WARNINGS} PUBLIC ${EMGSS_FP_FLAGS})
  if(EMGSS_HAVE_LIBM)
    target_link_libraries(emgss_core_shared PUBLIC m)
  endif()
  set_target_properties(emgss_core_shared PROPERTIES OUTPUT_NAME emgss_core
    VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME emgss_core_shared)
  add_library(emgss::emgss_core_shared ALIAS emgss_core_shared)
endif()

# ---- emgss_offline: simulation and calibration (hosted; double; may allocate; no stdio) ----
if(NOT CMAKE_CROSSCOMPILING)
  file(GLOB EMGSS_OFFLINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/offline/*.c)
  if(EMGSS_OFFLINE_SOURCES)
    add_library(emgss_offline STATIC ${EMGSS_OFFLINE_SOURCES})
    target_link_libraries(emgss_offline PUBLIC emgss_core)
    target_include_directories(emgss_offline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_options(emgss_offline PRIVATE ${EMGSS_WARNINGS})
    add_library(emgss::emgss_offline ALIAS emgss_offline)
  endif()
endif()

# ---- emgss_io + CLI (hosted only) ----
if(EMGSS_BUILD_CLI AND NOT CMAKE_CROSSCOMPILING)
  file(GLOB EMGSS_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.c)
  if(EMGSS_IO_SOURCES)
    add_library(emgss_io STATIC ${EMGSS_IO_SOURCES})
    target_link_libraries(emgss_io PUBLIC emgss_core)
    target_include_directories(emgss_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_options(emgss_io PRIVATE ${EMGSS_WARNINGS})
    add_library(emgss::emgss_io ALIAS emgss_io)
  endif()
  file(GLOB EMGSS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli/*.c)
  if(EMGSS_CLI_SOURCES)
    add_executable(emgss ${EMGSS_CLI_SOURCES})
    target_link_libraries(emgss PRIVATE emgss_io emgss_offline emgss_core)
    target_compile_options(emgss PRIVATE ${EMGSS_WARNINGS})
    target_compile_definitions(emgss PRIVATE EMGSS_VERSION_STRING="${PROJECT_VERSION}")
    install(TARGETS emgss RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()

# ---- install: headers, libs, CMake package config, pkg-config ----
install(DIRECTORY include/emgss DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/emgss/emgss_config.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/emgss)
set(EMGSS_INSTALL_TARGETS emgss_core)
foreach(t emgss_offline emgss_io)
  if(TARGET ${t})
    list(APPEND EMGSS_INSTALL_TARGETS ${t})
  endif()
endforeach()
if(TARGET emgss_core_shared)
  list(APPEND EMGSS_INSTALL_TARGETS emgss_core_shared)
endif()
install(TARGETS ${EMGSS_INSTALL_TARGETS} EXPORT emgssTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT emgssTargets NAMESPACE emgss:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgss)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/emgssConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/emgssConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgss)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/emgssConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/emgssConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/emgssConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgss)
# pkg-config: one .pc per installed library, relocatable (prefix found from ${pcfiledir}).
# -lm is in Libs, not Libs.private: the static libemgss_core.a needs it and a plain
# `pkg-config --libs emgss` must link.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(EMGSS_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH EMGSS_PC_UP "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
  string(REGEX REPLACE "/$" "" EMGSS_PC_UP "${EMGSS_PC_UP}")
  set(EMGSS_PC_PREFIX "\${pcfiledir}/${EMGSS_PC_UP}")
endif()
set(EMGSS_PC_LIBM "")
if(EMGSS_HAVE_LIBM)
  set(EMGSS_PC_LIBM " -lm")
endif()
set(EMGSS_PC_FILES emgss)
foreach(t emgss_io emgss_offline)
  if(TARGET ${t})
    list(APPEND EMGSS_PC_FILES ${t})
  endif()
endforeach()
foreach(pc ${EMGSS_PC_FILES})
  configure_file(cmake/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

if(EMGSS_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EMGSS_BUILD_BENCH AND NOT CMAKE_CROSSCOMPILING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
