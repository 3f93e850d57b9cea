# formtune_bench: every *_bench.cpp here, one Google Benchmark program.
file(GLOB FORMTUNE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(formtune_bench ${FORMTUNE_BENCH_SOURCES})
target_include_directories(formtune_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(formtune_bench PRIVATE formtune::formats benchmark::benchmark benchmark::benchmark_main
  $<TARGET_NAME_IF_EXISTS:formtune_tuning_formats>
  $<TARGET_NAME_IF_EXISTS:formtune_identification_formats>
  # linear_solver_bench.cpp: SUNDIALS' dense solver beside the fixed-size one.
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::nvecserial_shared)
target_compile_definitions(formtune_bench PRIVATE FORMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(formtune_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FORMTUNE_PROGRAM_DIR})

if(FORMTUNE_BUILD_TESTS)
  # The names reports/benchmarks/README.md, latest.json and the SciPy peer
  # look up ("BM_Episode/exp1/pd_smcv/continuous"): present, and no name
  # with a space (a formatter once spaced the slashes of the macro arguments).
  add_test(NAME benchmark_names
    COMMAND sh -c "list=$($<TARGET_FILE:formtune_bench> --benchmark_list_tests) && echo \"$list\" | grep -qx 'BM_Episode/exp1/pd_smcv/continuous' && echo \"$list\" | grep -qx 'BM_EpisodeGradient/exp1/pd_smcv/sampled_0.1/8' && ! echo \"$list\" | grep ' '")
endif()
