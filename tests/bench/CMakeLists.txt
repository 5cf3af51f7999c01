# Benchmarks are programs that print figures; they are built but not run by ctest.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_b ${_benches})
  get_filename_component(_name ${_b} NAME_WE)
  add_executable(${_name} ${_b})
  target_link_libraries(${_name} PRIVATE cl_frontend cl_rewrite cl_bake cl_render)
  target_compile_definitions(${_name} PRIVATE CL_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared" CL_SHADERS_DIR="${CMAKE_SOURCE_DIR}/shaders")
endforeach()
