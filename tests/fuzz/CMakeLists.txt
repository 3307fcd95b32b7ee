# libFuzzer targets (clang only; tools/fuzz configures this build with TILTBOX_FUZZ=ON).
foreach(target fuzz_scene fuzz_packing fuzz_checkpoint)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE tiltbox_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
