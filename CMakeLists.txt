cmake_minimum_required(VERSION 3.25)
project(apparent_relief VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(AR_BUILD_TESTS "Build the test suite" ON)
option(AR_BUILD_BENCHMARKS "Build the benchmark harness" ON)
option(AR_WERROR "Treat warnings in the project's own code as errors" OFF)

# Every dependency comes from a Debian 12 package (scripts/install-deps.sh).
find_package(VulkanHeaders REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(OpenMesh REQUIRED CONFIG)
find_package(OpenEXR REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
find_path(VOLK_INCLUDE_DIR volk.h REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# Flags for the project's own code only (volk.c and system headers are not ours).
# -Wno-missing-field-initializers: Vulkan's `VkFoo info{VK_STRUCTURE_TYPE_FOO}` idiom
# value-initializes every other member on purpose.
set(AR_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
if(AR_WERROR)
  list(APPEND AR_WARNINGS -Werror)
endif()

# volk ships as a source file in libvulkan-volk-dev; it is compiled, not copied.
add_library(ar_volk STATIC ${VOLK_INCLUDE_DIR}/volk.c)
target_include_directories(ar_volk SYSTEM PUBLIC ${VOLK_INCLUDE_DIR})
target_compile_definitions(ar_volk PUBLIC VK_NO_PROTOTYPES)
target_link_libraries(ar_volk PUBLIC Vulkan::Headers ${CMAKE_DL_LIBS})
set_target_properties(ar_volk PROPERTIES POSITION_INDEPENDENT_CODE ON)

# GLSL -> SPIR-V -> C++ arrays, embedded in the library.
add_subdirectory(glsl)

file(GLOB_RECURSE AR_LIBRARY_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/passes/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/renderer/*.cpp)

add_library(apparent_relief STATIC ${AR_LIBRARY_SOURCES} ${AR_SHADER_SOURCES})
add_dependencies(apparent_relief ar_shaders)
target_include_directories(apparent_relief PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${AR_SHADER_INCLUDE_DIR})
target_compile_options(apparent_relief PRIVATE ${AR_WARNINGS})
target_compile_definitions(apparent_relief PUBLIC
  AR_VERSION_STRING="${PROJECT_VERSION}"
  GLM_FORCE_RADIANS GLM_FORCE_DEPTH_ZERO_TO_ONE)
target_link_libraries(apparent_relief
  PUBLIC ar_volk glm::glm Threads::Threads
  PRIVATE TinyGLTF::TinyGLTF OpenMeshCore OpenMeshTools OpenEXR::OpenEXR PNG::PNG)
set_target_properties(apparent_relief PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(tools)

if(AR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AR_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
