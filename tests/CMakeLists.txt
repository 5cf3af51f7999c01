# One Catch2 binary per stage folder, so a stage's tests build on their own.
add_library(cl_catch_main STATIC catch_main.cpp)
target_link_libraries(cl_catch_main PUBLIC Catch2::Catch2)
target_compile_definitions(cl_catch_main PUBLIC
  CL_TEST_DATA="${CMAKE_SOURCE_DIR}/tests"
  CL_SHADERS_DIR="${CMAKE_SOURCE_DIR}/shaders"
  CL_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")

function(cl_test_dir dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(_src)
    add_executable(test_${dir} ${_src})
    target_link_libraries(test_${dir} PRIVATE cl_catch_main ${ARGN})
    add_test(NAME ${dir} COMMAND test_${dir})
    set_tests_properties(${dir} PROPERTIES WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endif()
endfunction()

cl_test_dir(core cl_frontend cl_emit)
cl_test_dir(frontend cl_frontend cl_emit)
cl_test_dir(corpus cl_rewrite cl_frontend cl_emit)
cl_test_dir(rewrite cl_rewrite cl_frontend)
cl_test_dir(eval cl_bake cl_frontend cl_rewrite)
cl_test_dir(render cl_render cl_frontend cl_rewrite)
cl_test_dir(metrics cl_metrics)
cl_test_dir(pipeline cl_pipeline cl_trade)
cl_test_dir(image cl_render cl_frontend cl_rewrite cl_bake)

add_subdirectory(bench)
if(CLOSURE_LOD_FUZZ)
  add_subdirectory(fuzz)
endif()

# End-to-end checks of the closure-lod command itself.
add_test(NAME cli_batch_texture_deps
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch_texture_deps.sh $<TARGET_FILE:closure-lod>)
add_test(NAME cli_truncated_texture
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/truncated_texture.sh $<TARGET_FILE:closure-lod>)
add_test(NAME cli_render_material_error
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/render_material_error.sh $<TARGET_FILE:closure-lod>)
