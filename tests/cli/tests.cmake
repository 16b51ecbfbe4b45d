# CLI tests: emgss on bundled data and hand-made broken inputs (bash; see cli_test.sh).
if(TARGET emgss)
  # the exported header is compiled against this build's core: same sanitizer runtime
  set(EMGSS_CLI_TEST_LDFLAGS "")
  if(EMGSS_SANITIZE)
    set(EMGSS_CLI_TEST_LDFLAGS "-fsanitize=address,undefined")
  endif()
  add_test(NAME cli_roundtrip
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_test.sh $<TARGET_FILE:emgss> ${PROJECT_SOURCE_DIR}
            ${CMAKE_C_COMPILER} ${PROJECT_BINARY_DIR}/include $<TARGET_FILE:emgss_core> "${EMGSS_CLI_TEST_LDFLAGS}")
  set_tests_properties(cli_roundtrip PROPERTIES TIMEOUT 600)
  add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_errors.sh $<TARGET_FILE:emgss> ${PROJECT_SOURCE_DIR})
  add_test(NAME cli_traps COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_traps.sh $<TARGET_FILE:emgss> ${PROJECT_SOURCE_DIR})
  add_test(NAME cli_sto COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_sto.sh $<TARGET_FILE:emgss>)
  add_test(NAME cli_uci COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_uci.sh $<TARGET_FILE:emgss> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_uci PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  add_test(NAME cli_plot COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_plot.sh $<TARGET_FILE:emgss>)
  set_tests_properties(cli_plot PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
if(TARGET emgss)
  add_test(NAME cli_eval COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_eval.sh $<TARGET_FILE:emgss> ${CMAKE_C_COMPILER}
                                  "${EMGSS_CLI_TEST_LDFLAGS}")
  set_tests_properties(cli_eval PROPERTIES TIMEOUT 600)
endif()
