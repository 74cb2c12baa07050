find_package(GTest REQUIRED)
include(GoogleTest)

# One executable for every test file; tests/support holds shared fixtures and the
# double-precision CPU references of SPEC.md.
# tests/reference_passes holds the descriptor's stages as separate passes (smoothing, normal
# gradients, curvedness, combining; their kernels in tests/glsl): each is tested alone against
# the double reference, and the chain's fused passes are checked against them.
file(GLOB AR_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reference_passes/*.cpp)
# The ARM canvas tests need the viewer core library (tools/CMakeLists.txt, AR_BUILD_TOOLS).
if(NOT TARGET ar_viewer_core)
  list(FILTER AR_TEST_SOURCES EXCLUDE REGEX "/test_arm_canvas\\.cpp$")
endif()
# The viewer's animated G-buffer (tools/CMakeLists.txt) is tested here when the tools are built.
if(NOT TARGET ar_viewer_anim)
  list(FILTER AR_TEST_SOURCES EXCLUDE REGEX "test_viewer_anim_gbuffer\\.cpp$")
endif()
include(${AR_SOURCE_DIR}/cmake/EmbedShaders.cmake)
ar_embed_shaders(test_shader_sources test_shader_include ${CMAKE_CURRENT_SOURCE_DIR}/glsl kTestShaders)
add_executable(ar_tests ${AR_TEST_SOURCES} ${test_shader_sources})
add_dependencies(ar_tests kTestShaders_spirv)
target_include_directories(ar_tests PRIVATE ${test_shader_include})
if(TARGET ar_viewer_core)
  target_link_libraries(ar_tests PRIVATE ar_viewer_core)
endif()
target_link_libraries(ar_tests PRIVATE apparent_relief GTest::gtest OpenMeshCore OpenMeshTools OpenEXR::OpenEXR PNG::PNG TinyGLTF::TinyGLTF)
if(TARGET ar_viewer_anim)
  target_link_libraries(ar_tests PRIVATE ar_viewer_anim)
  add_test(NAME ViewerAnim.LinksBesideTheLoader COMMAND ar_viewer_anim_link_check)
endif()
target_compile_options(ar_tests PRIVATE ${AR_WARNINGS})
target_compile_definitions(ar_tests PRIVATE
  AR_SHARED_DATA_DIR="${AR_SOURCE_DIR}/../shared/data"
  AR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  AR_TOOLS_DIR="${PROJECT_BINARY_DIR}/tools")
# ar-view (tests/test_viewer.cpp, under xvfb-run): built only with GLFW and Dear ImGui.
if(TARGET ar-view)
  target_compile_definitions(ar_tests PRIVATE AR_VIEWER="$<TARGET_FILE:ar-view>")
  add_dependencies(ar_tests ar-view)
endif()
foreach(tool ar-curvature ar-dump)
  if(TARGET ${tool})
    add_dependencies(ar_tests ${tool})
  endif()
endforeach()
# Each test runs in its own process: a crash or a validation message fails only that test.
ar_keep_libraries_loaded(ar_tests)
gtest_discover_tests(ar_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The C ABI from C, the shared library's exports and the installed package with the sample hosts.
add_subdirectory(package)
if(TARGET apparent_relief_shared)
  add_executable(ar_capi_c_smoke ${CMAKE_CURRENT_SOURCE_DIR}/capi_c/capi_smoke.c)
  set_target_properties(ar_capi_c_smoke PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(ar_capi_c_smoke PRIVATE -Wall -Wextra -pedantic -Werror)
  target_link_libraries(ar_capi_c_smoke PRIVATE apparent_relief_shared)
  add_test(NAME CApiC.SmokeFromC99 COMMAND ar_capi_c_smoke)
endif()
add_test(NAME SubdirHost.AddSubdirectoryConfiguresAndBuildsShaders
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/subdir_host/run.sh ${AR_SOURCE_DIR})
set_tests_properties(SubdirHost.AddSubdirectoryConfiguresAndBuildsShaders PROPERTIES TIMEOUT 300)
