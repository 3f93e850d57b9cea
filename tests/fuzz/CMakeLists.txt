# libFuzzer targets, one per reader (scripts/fuzz.sh builds them with clang++
# in build-fuzz under ASan+UBSan and runs each on its seed corpus in
# tests/fuzz/corpus/<target>). Configured only with -DFORMTUNE_FUZZ=ON.
set(FORMTUNE_FUZZ_TARGETS
  fuzz_scenario_yaml=formtune::formats
  fuzz_tuning_yaml=formtune::tuning_formats
  fuzz_sweep_yaml=formtune::tuning_formats
  fuzz_identified_robot=formtune::identification_formats
  fuzz_controller_file=formtune::formats
  fuzz_identification_csv=formtune::identification_formats
  fuzz_pose_log=formtune::identification_formats
  fuzz_tuning_history=formtune::tuning_formats
  fuzz_sweep_history=formtune::tuning_formats)
foreach(entry IN LISTS FORMTUNE_FUZZ_TARGETS)
  string(REPLACE "=" ";" entry "${entry}")
  list(GET entry 0 target)
  list(GET entry 1 library)
  if(NOT TARGET ${library})
    continue()
  endif()
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${library})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
