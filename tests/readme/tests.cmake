# The README's library example: it compiles, runs, and README.md holds exactly this file.
add_executable(readme_example ${CMAKE_CURRENT_LIST_DIR}/example.c)
target_link_libraries(readme_example PRIVATE emgss_core)
target_compile_options(readme_example PRIVATE ${EMGSS_WARNINGS})
add_test(NAME readme_example COMMAND readme_example)
set_tests_properties(readme_example PROPERTIES PASS_REGULAR_EXPRESSION "frame 99: angle")
add_test(NAME readme_example_in_sync
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DEXAMPLE=${CMAKE_CURRENT_LIST_DIR}/example.c
          -P ${CMAKE_CURRENT_LIST_DIR}/check_sync.cmake)
