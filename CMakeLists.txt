cmake_minimum_required(VERSION 3.25)
project(closure_lod VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(CLOSURE_LOD_SANITIZE "Build with ASan and UBSan" OFF)
option(CLOSURE_LOD_WERROR "Treat warnings as errors" OFF)
option(CLOSURE_LOD_FUZZ "Build the libFuzzer targets (clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(Dependencies)

add_compile_options(-Wall -Wextra)
if(CLOSURE_LOD_WERROR)
  add_compile_options(-Werror)
endif()
if(CLOSURE_LOD_FUZZ)
  # Instrument every library for coverage; the fuzz targets add the libFuzzer main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(CLOSURE_LOD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every stage is one static library made of the .cpp files in its folder, so adding
# a file needs no CMake edit. Dependencies run downwards in the pipeline order.
function(cl_stage name dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${dir}/*.cpp)
  if(NOT _src)  # a stage folder that has no sources yet
    set(_src ${CMAKE_BINARY_DIR}/generated/empty_${name}.cpp)
    file(WRITE ${_src} "// empty stage\n")
  endif()
  add_library(${name} STATIC ${_src})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

# The closure catalog is data; it is compiled in so the binary is self-contained.
set(CL_CATALOG_JSON ${CMAKE_SOURCE_DIR}/closures/catalog.json)
set(CL_CATALOG_CPP ${CMAKE_BINARY_DIR}/generated/catalog_data.cpp)
add_custom_command(
  OUTPUT ${CL_CATALOG_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${CL_CATALOG_JSON} -DOUT=${CL_CATALOG_CPP} -P ${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CL_CATALOG_JSON} ${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake)

cl_stage(cl_core core fmt::fmt)
cl_stage(cl_algebra algebra cl_core nlohmann_json::nlohmann_json)
target_sources(cl_algebra PRIVATE ${CL_CATALOG_CPP})
cl_stage(cl_frontend frontend cl_algebra pugixml::pugixml)
cl_stage(cl_emit emit cl_algebra nlohmann_json::nlohmann_json)
cl_stage(cl_rewrite_base rewrite cl_algebra cl_emit xxhash)
# The shipped rule sets' programs compiled to C++ (src/rewrite/compiled_rules.h): rulegen
# loads each rule file with the interpreter-only library and writes its programs out.
# cl_rewrite is both; the compiled sets install themselves at start-up, so nothing
# references their objects and they are linked whole.
add_executable(rulegen ${CMAKE_SOURCE_DIR}/src/rewrite/rulegen/main.cpp)
target_link_libraries(rulegen PRIVATE cl_rewrite_base)
file(GLOB CL_RULE_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/rules/*.rules)
set(CL_COMPILED_RULES)
foreach(_rules ${CL_RULE_FILES})
  get_filename_component(_stem ${_rules} NAME_WE)
  set(_out ${CMAKE_BINARY_DIR}/generated/rules_${_stem}.cpp)
  add_custom_command(
    OUTPUT ${_out}
    COMMAND rulegen ${_rules} ${_stem} ${_out}
    DEPENDS rulegen ${_rules}
    COMMENT "Compiling the programs of rules/${_stem}.rules to C++"
    VERBATIM)
  list(APPEND CL_COMPILED_RULES ${_out})
endforeach()
add_library(cl_rules_compiled STATIC ${CL_COMPILED_RULES})
target_link_libraries(cl_rules_compiled PUBLIC cl_rewrite_base)
add_library(cl_rewrite INTERFACE)
target_link_libraries(cl_rewrite INTERFACE cl_rewrite_base "$<LINK_LIBRARY:WHOLE_ARCHIVE,cl_rules_compiled>")
cl_stage(cl_eval eval cl_algebra OpenImageIO::OpenImageIO OpenEXR::OpenEXR PkgConfig::OCIO TBB::tbb)
# The evaluator's lane loops: sqrt setting errno (a branch per lane) keeps length,
# distance and normalize scalar; nothing reads errno, and no value changes. (GCC 12
# ignores this option in #pragma GCC optimize.)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/eval/evaluator.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The same for the tracer's lobes, BSDF mixture and environment: every square root of
# a sample (half vectors, G1, Fresnel, normalisations) otherwise tests for a negative
# argument and branches to libm's sqrtf for errno; the values are the same. The lobes
# also go without SLP vectorisation, which packs their scalar dot products and
# half vectors into SSE lanes at the cost of more shuffles than it saves (-7 % of the
# GGX lobe's instructions without it; the same operations per value, so the same bits).
file(GLOB CL_RENDER_LOBE_SRC CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/render/lobes_*.cpp)
set_source_files_properties(${CL_RENDER_LOBE_SRC} PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-tree-slp-vectorize")
# The BSDF's one-lobe paths and the integrator's vertex code (scalar Vec3 arithmetic) also
# go without SLP vectorisation: fewer instructions on every reference case (-0.7 to -1.9 %
# of own instructions per sample under callgrind), the same operations per value.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/bsdf.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-tree-slp-vectorize")
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/microfacet.cpp
  ${CMAKE_SOURCE_DIR}/src/render/environment.cpp ${CMAKE_SOURCE_DIR}/src/render/distribution.cpp
  PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The same for the integrator and the plan's shading, where a lone diffuse lobe's
# eval and sample (bsdf.h), the shading frame and the light sample are inline, and for
# the world's shading point and area-light point (their normal's normalize).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/integrator.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-tree-slp-vectorize")
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/closure_plan.cpp
  ${CMAKE_SOURCE_DIR}/src/render/world.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
cl_stage(cl_bake bake cl_eval tinyobjloader::tinyobjloader)
cl_stage(cl_metrics metrics)
cl_stage(cl_pipeline pipeline cl_core nlohmann_json::nlohmann_json TBB::tbb xxhash)
cl_stage(cl_render render cl_eval cl_metrics embree tinyobjloader::tinyobjloader)

cl_stage(cl_trade trade cl_render cl_rewrite cl_frontend cl_metrics cl_bake cl_emit)

file(GLOB CL_CLI_SRC CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(closure-lod ${CL_CLI_SRC})
target_link_libraries(closure-lod PRIVATE cl_frontend cl_emit cl_rewrite cl_bake cl_render cl_pipeline cl_trade CLI11::CLI11)

target_compile_definitions(cl_core PUBLIC
  CL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CL_RULES_DIR="${CMAKE_SOURCE_DIR}/rules")

enable_testing()
add_subdirectory(tests)
