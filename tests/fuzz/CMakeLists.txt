# Stand-alone build of the loader fuzz harness (tests/fuzz/run_campaign.sh configures it with
# afl-gcc-fast / afl-g++-fast): only the sources the loaders need, so that an instrumented
# build takes a minute rather than the whole engine's Vulkan stack.
cmake_minimum_required(VERSION 3.20)
project(ar_fuzz C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(AR_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(Threads REQUIRED)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(OpenEXR REQUIRED CONFIG)
find_path(AR_LIBDEFLATE_INCLUDE_DIR libdeflate.h REQUIRED)  # the EXR writer's ZIP chunks
find_library(AR_LIBDEFLATE_LIBRARY deflate REQUIRED)
find_package(PNG REQUIRED)
find_package(glm REQUIRED CONFIG)
find_package(VulkanHeaders REQUIRED CONFIG)  # engine/core/result.hpp names VkResult

set(AR_LOADER_SOURCES
  ${AR_ROOT}/engine/core/result.cpp
  ${AR_ROOT}/engine/mesh/mesh_io.cpp
  ${AR_ROOT}/engine/mesh/mesh_parsers.cpp
  ${AR_ROOT}/engine/mesh/mesh_repair.cpp
  ${AR_ROOT}/engine/mesh/gltf_access.cpp
  ${AR_ROOT}/engine/image/image.cpp
  ${AR_ROOT}/engine/image/image_io.cpp
  ${AR_ROOT}/engine/image/atomic_write.cpp
  ${AR_ROOT}/engine/image/exr_writer.cpp
  ${AR_ROOT}/engine/image/exr_zip_chunk.cpp
  ${AR_ROOT}/engine/image/deflate_runs.cpp
  ${AR_ROOT}/engine/styles/textures.cpp
  ${AR_ROOT}/tests/support/loader_seeds.cpp)
add_library(ar_loaders STATIC ${AR_LOADER_SOURCES})
target_include_directories(ar_loaders PUBLIC ${AR_ROOT} ${AR_ROOT}/include)
target_compile_definitions(ar_loaders PUBLIC GLM_FORCE_RADIANS GLM_FORCE_DEPTH_ZERO_TO_ONE VK_NO_PROTOTYPES)
target_compile_options(ar_loaders PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
target_include_directories(ar_loaders SYSTEM PRIVATE ${AR_LIBDEFLATE_INCLUDE_DIR})
target_link_libraries(ar_loaders PUBLIC Vulkan::Headers glm::glm TinyGLTF::TinyGLTF OpenEXR::OpenEXR OpenEXR::OpenEXRCore
                      ${AR_LIBDEFLATE_LIBRARY} PNG::PNG Threads::Threads)

# How the harness meets AFL++ (fuzz_loader.cpp): plugin (afl-g++-fast as the compiler),
# tracepc (plain g++ with -fsanitize-coverage=trace-pc, afl_trace_pc.c and AFL++'s runtime),
# classic (afl-g++ as the compiler, no persistent loop) or none (a plain replay binary).
set(AR_FUZZ_MODE none CACHE STRING "plugin | tracepc | classic | none")
option(AR_FUZZ_SANITIZE "ASan + UBSan in the tracepc build (afl-cc builds use AFL_USE_ASAN)" OFF)
if(AR_FUZZ_MODE STREQUAL "tracepc")
  find_file(AR_AFL_RUNTIME afl-compiler-rt.o PATHS /usr/lib/afl /usr/local/lib/afl NO_DEFAULT_PATH REQUIRED)
  # Every loader source is instrumented, so everything linking ar_loaders gets the callback
  # and the runtime; the callback itself is built without the flag.
  add_library(ar_afl_trace_pc OBJECT afl_trace_pc.c)
  target_compile_options(ar_loaders PUBLIC -fsanitize-coverage=trace-pc)
  target_sources(ar_loaders PRIVATE $<TARGET_OBJECTS:ar_afl_trace_pc>)
  target_link_libraries(ar_loaders PUBLIC ${AR_AFL_RUNTIME} ${CMAKE_DL_LIBS})
endif()
if(AR_FUZZ_SANITIZE)
  target_compile_options(ar_loaders PUBLIC -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(ar_loaders PUBLIC -fsanitize=address,undefined)
endif()
add_executable(ar_fuzz_loader fuzz_loader.cpp)
target_link_libraries(ar_fuzz_loader PRIVATE ar_loaders)
if(AR_FUZZ_MODE STREQUAL "tracepc")
  target_compile_definitions(ar_fuzz_loader PRIVATE AR_FUZZ_TRACE_PC)
elseif(NOT AR_FUZZ_MODE STREQUAL "plugin")
  target_compile_definitions(ar_fuzz_loader PRIVATE AR_FUZZ_NO_PERSISTENT)
endif()
add_executable(ar_fuzz_seeds write_seeds.cpp)
target_link_libraries(ar_fuzz_seeds PRIVATE ar_loaders)

# The loader mutation and regression tests (tests/test_loader_mutation.cpp) and the render
# graph's planner tests (tests/test_graph_plan.cpp: ordering, culling, lifetimes, aliasing,
# barriers, the declaration checks; no device) on these sources alone: `make test` builds them
# with ASan + UBSan (build-sanitize-loaders/) and runs them after the normal suite, a sanitizer
# pass over every loader and the graph in a few minutes of build.
find_package(GTest QUIET)
find_path(VOLK_INCLUDE_DIR volk.h)
if(GTest_FOUND AND VOLK_INCLUDE_DIR)
  add_executable(ar_loader_tests ${AR_ROOT}/tests/test_loader_mutation.cpp ${AR_ROOT}/tests/test_graph_plan.cpp
                                 ${AR_ROOT}/engine/graph/render_graph.cpp ${AR_ROOT}/engine/graph/access.cpp)
  target_include_directories(ar_loader_tests PRIVATE ${VOLK_INCLUDE_DIR})
  target_compile_options(ar_loader_tests PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
  target_link_libraries(ar_loader_tests PRIVATE ar_loaders GTest::gtest GTest::gtest_main)
  target_compile_definitions(ar_loader_tests PRIVATE AR_TEST_DATA_DIR="${AR_ROOT}/tests/data"
                                                     AR_SHARED_DATA_DIR="${AR_ROOT}/../shared/data")
endif()
