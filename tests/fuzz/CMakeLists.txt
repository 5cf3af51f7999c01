# libFuzzer targets (clang only): configure with -DCLOSURE_LOD_FUZZ=ON and
# CMAKE_CXX_COMPILER=clang++-14; cmake/fuzz.sh does that and runs them.
foreach(_f fuzz_frontend fuzz_rules fuzz_scene)
  add_executable(${_f} ${_f}.cpp)
  target_link_libraries(${_f} PRIVATE cl_frontend cl_rewrite)
  target_compile_options(${_f} PRIVATE -fsanitize=fuzzer)
  target_link_options(${_f} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_scene PRIVATE cl_render)
