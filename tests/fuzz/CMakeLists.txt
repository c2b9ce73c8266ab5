# libFuzzer targets for the readers of untrusted files (clang only).
foreach(target mesh_reader image_reader)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_mesh_reader PRIVATE fabmark_geometry)
target_link_libraries(fuzz_image_reader PRIVATE fabmark_image)
