foreach(tool curvature dump)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${tool}_main.cpp)
  if(EXISTS ${src})
    add_executable(ar-${tool} ${src})
    target_link_libraries(ar-${tool} PRIVATE apparent_relief CLI11::CLI11)
    target_compile_options(ar-${tool} PRIVATE ${AR_WARNINGS})
    ar_keep_libraries_loaded(ar-${tool})
  endif()
endforeach()

# --- ar_viewer_core: the viewer's device-independent parts (CPU ARM canvas, ...) ------------
# A static library of its own so that the tests (tests/test_arm_canvas.cpp) link it without
# the viewer executable; the ar-view executable, when added here, links it too.
add_library(ar_viewer_core STATIC ${CMAKE_CURRENT_SOURCE_DIR}/viewer/arm_canvas.cpp)
# apparent_relief is PRIVATE (linked, its flags kept to this library's own sources): the
# viewer's units use the loader's prototypes, which the module's VK_NO_PROTOTYPES and volk
# renaming would take away (see ar_viewer_anim below).
target_include_directories(ar_viewer_core PUBLIC ${AR_SOURCE_DIR} ${AR_SOURCE_DIR}/include)
target_compile_definitions(ar_viewer_core PUBLIC GLM_FORCE_RADIANS GLM_FORCE_DEPTH_ZERO_TO_ONE)
target_link_libraries(ar_viewer_core PUBLIC Vulkan::Headers glm::glm PRIVATE apparent_relief)
target_compile_options(ar_viewer_core PRIVATE ${AR_WARNINGS})

# --- ar_viewer_anim: the animated-glTF G-buffer of the viewer (tools/viewer/animated_gbuffer.hpp) ---
# A static library the viewer executable links. The viewer calls Vulkan through the loader's
# prototypes (<vulkan/vulkan.h>, libvulkan); this library calls it through the module's volk
# with renamed symbols. So apparent_relief is linked PRIVATE: its build flags (VK_NO_PROTOTYPES,
# the volk renaming) stay on this library's own sources and never reach the viewer's. What
# the header needs (the module's C++ headers, the C ABI, glm, the Vulkan headers) is PUBLIC.
# Without the loader's development files (libvulkan-dev) the library is left out, and so is
# its test (tests/CMakeLists.txt checks for the target).
find_package(Vulkan)
if(NOT Vulkan_FOUND)
  message(STATUS "ar_viewer_anim: the Vulkan loader library was not found; the viewer's animated G-buffer is not built")
else()
  # Shaders -> SPIR-V arrays in headers (anim_gbuffer_vert.h: anim_gbuffer_vert_spv), with
  # include/ on the include path for apparent_relief/ar_gbuffer.glsl.
  set(AR_VIEWER_SHADER_DIR ${CMAKE_CURRENT_BINARY_DIR}/viewer_shaders)
  set(AR_VIEWER_SHADER_HEADERS)
  foreach(stage vert frag)
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/viewer/shaders/anim_gbuffer.${stage})
    set(out ${AR_VIEWER_SHADER_DIR}/anim_gbuffer_${stage}.h)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${AR_VIEWER_SHADER_DIR}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.3 -I${AR_SOURCE_DIR}/include
              --vn anim_gbuffer_${stage}_spv -o ${out} ${src}
      DEPENDS ${src} ${AR_SOURCE_DIR}/include/apparent_relief/ar_gbuffer.glsl
      COMMENT "glslangValidator anim_gbuffer.${stage}"
      VERBATIM)
    list(APPEND AR_VIEWER_SHADER_HEADERS ${out})
  endforeach()
  add_library(ar_viewer_anim STATIC viewer/animated_gbuffer.cpp viewer/animated_gbuffer.hpp ${AR_VIEWER_SHADER_HEADERS})
  target_include_directories(ar_viewer_anim PRIVATE ${AR_VIEWER_SHADER_DIR})
  target_include_directories(ar_viewer_anim PUBLIC ${AR_SOURCE_DIR} ${AR_SOURCE_DIR}/include)
  # The glm settings the module is built with, so that both sides see the same glm.
  target_compile_definitions(ar_viewer_anim PUBLIC GLM_FORCE_RADIANS GLM_FORCE_DEPTH_ZERO_TO_ONE)
  target_link_libraries(ar_viewer_anim PUBLIC Vulkan::Vulkan glm::glm PRIVATE apparent_relief)
  target_compile_options(ar_viewer_anim PRIVATE ${AR_WARNINGS})
  # The header compiles in a unit that uses the loader's prototypes, as the viewer's do, and the
  # library links beside libvulkan (no symbol of the two collides). Built, never installed; run
  # by tests/CMakeLists.txt (ViewerAnim.LinksBesideTheLoader).
  add_executable(ar_viewer_anim_link_check viewer/link_check.cpp)
  target_link_libraries(ar_viewer_anim_link_check PRIVATE ar_viewer_anim)
  target_compile_options(ar_viewer_anim_link_check PRIVATE ${AR_WARNINGS})
endif()

# --- ar-view, the interactive viewer (tools/viewer/CMakeLists.txt, docs/VIEWER.md) ---
if(TARGET ar_viewer_anim)
  add_subdirectory(viewer)
endif()
