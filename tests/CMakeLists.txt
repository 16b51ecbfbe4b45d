# SPDX-License-Identifier: MIT
# Every tests/{unit,golden,property}/*.c is one CTest executable linked with the test harness.
add_library(emgss_testcommon STATIC common/ref.c)
target_include_directories(emgss_testcommon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_definitions(emgss_testcommon PUBLIC
  EMGSS_REF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden/ref"
  EMGSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EMGSS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_link_libraries(emgss_testcommon PUBLIC emgss_core)
target_compile_options(emgss_testcommon PRIVATE ${EMGSS_WARNINGS} -Wno-missing-prototypes)

file(GLOB EMGSS_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/golden/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/property/*.c)
foreach(src ${EMGSS_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE emgss_testcommon emgss_core)
  foreach(t emgss_offline emgss_io)
    if(TARGET ${t})
      target_link_libraries(${name} PRIVATE ${t})
    endif()
  endforeach()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${EMGSS_WARNINGS} -Wno-missing-prototypes)
  add_test(NAME ${name} COMMAND ${name})
  # A test that finds ../shared absent prints SKIP and exits 77.
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

# Extra test definitions contributed per area (CLI tests, example builds, ...).
file(GLOB EMGSS_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(f ${EMGSS_TEST_CMAKE})
  include(${f})
endforeach()

# The model-file export test compiles a generated header with the project's own compiler.
if(TARGET test_model_file)
  target_compile_definitions(test_model_file PRIVATE
    EMGSS_TEST_C_COMPILER="${CMAKE_C_COMPILER}"
    EMGSS_TEST_INCLUDE_DIRS="${PROJECT_SOURCE_DIR}/include:${PROJECT_BINARY_DIR}/include")
endif()
