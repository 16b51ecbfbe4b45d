# The firmware example of docs/estimator.md: compiles, runs, runs with the heap forbidden
# (malloc & co. wrapped to abort), and the doc holds exactly this file.
add_executable(firmware_example ${CMAKE_CURRENT_LIST_DIR}/example.c)
target_link_libraries(firmware_example PRIVATE emgss_core)
target_compile_options(firmware_example PRIVATE ${EMGSS_WARNINGS})
add_test(NAME firmware_example COMMAND firmware_example)
set_tests_properties(firmware_example PROPERTIES PASS_REGULAR_EXPRESSION "after 100 frames: angle")
if(NOT EMGSS_SANITIZE AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_executable(firmware_example_noheap ${CMAKE_CURRENT_LIST_DIR}/example.c ${CMAKE_CURRENT_LIST_DIR}/noheap_main.c)
  target_compile_definitions(firmware_example_noheap PRIVATE main=example_main)
  set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/noheap_main.c PROPERTIES COMPILE_OPTIONS "-Umain")
  target_link_libraries(firmware_example_noheap PRIVATE emgss_core)
  target_link_options(firmware_example_noheap PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free)
  add_test(NAME firmware_example_noheap COMMAND firmware_example_noheap)
  set_tests_properties(firmware_example_noheap PROPERTIES PASS_REGULAR_EXPRESSION "after 100 frames: angle")
endif()
add_test(NAME firmware_example_in_sync
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/docs/estimator.md -DEXAMPLE=${CMAKE_CURRENT_LIST_DIR}/example.c
          -P ${PROJECT_SOURCE_DIR}/tests/readme/check_sync.cmake)
# The firmware's reduced configuration check (EMGSS_FULL_CFG_CHECK OFF, docs/firmware.md): the
# estimator compiled at that level, linked ahead of emgss_core's own estimator (whose archive
# member is then not pulled in); everything else is the library's.
add_executable(firmware_sealed_init ${CMAKE_CURRENT_LIST_DIR}/sealed_init.c ${PROJECT_SOURCE_DIR}/src/estimator.c)
target_compile_definitions(firmware_sealed_init PRIVATE EMGSS_FULL_CFG_CHECK=0)
target_include_directories(firmware_sealed_init PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(firmware_sealed_init PRIVATE emgss_core)
target_compile_options(firmware_sealed_init PRIVATE ${EMGSS_WARNINGS})
add_test(NAME firmware_sealed_init COMMAND firmware_sealed_init)
