# SPDX-License-Identifier: MIT
# Benchmarks (built with the project, never run by ctest): see bench/run_bench.sh and
# docs/performance.md.
foreach(name bench_stages bench_estimator bench_calib bench_accuracy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.c)
    add_executable(${name} ${name}.c)
    target_link_libraries(${name} PRIVATE emgss_core)
    if(TARGET emgss_offline)
      target_link_libraries(${name} PRIVATE emgss_offline)
    endif()
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(${name} PRIVATE ${EMGSS_WARNINGS} -Wno-missing-prototypes)
  endif()
endforeach()

# the accuracy benchmark shares the tests' simulated-session helper
if(TARGET bench_accuracy)
  target_include_directories(bench_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
endif()

# the CSV reader alone (the parse half of `emgss estimate`): bench_io FILE [REPS]
if(TARGET emgss_io AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_io.c)
  add_executable(bench_io bench_io.c)
  target_link_libraries(bench_io PRIVATE emgss_io emgss_core)
  target_include_directories(bench_io PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(bench_io PRIVATE ${EMGSS_WARNINGS} -Wno-missing-prototypes)
endif()
