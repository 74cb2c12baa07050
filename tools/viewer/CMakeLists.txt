# ar-view, the interactive viewer (docs/VIEWER.md): GLFW + Dear ImGui (Debian's libimgui-dev
# ships the GLFW and Vulkan backends in libimgui.a) over the module's C API. Built when both
# are installed; scripts/install-deps.sh installs them.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(AR_GLFW QUIET IMPORTED_TARGET glfw3)
  pkg_check_modules(AR_IMGUI QUIET IMPORTED_TARGET imgui)
endif()
find_package(Vulkan QUIET)
find_program(AR_GLSLANG_VALIDATOR glslangValidator)
if(NOT AR_GLFW_FOUND OR NOT AR_IMGUI_FOUND OR NOT Vulkan_FOUND OR NOT AR_GLSLANG_VALIDATOR)
  message(STATUS "ar-view not built: needs libglfw3-dev, libimgui-dev, the Vulkan loader and glslangValidator")
  return()
endif()

set(AR_VIEWER_SHADER_DIR ${CMAKE_CURRENT_BINARY_DIR}/shaders)
set(AR_VIEWER_SHADER_HEADERS)
foreach(shader composite.vert composite.frag)
  string(REPLACE "." "_" var ${shader})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${shader})
  set(out ${AR_VIEWER_SHADER_DIR}/${var}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AR_VIEWER_SHADER_DIR}
    COMMAND ${AR_GLSLANG_VALIDATOR} -V --target-env vulkan1.3 --vn ${var}_spv -o ${out} ${src}
    DEPENDS ${src}
    COMMENT "glslangValidator ${shader}"
    VERBATIM)
  list(APPEND AR_VIEWER_SHADER_HEADERS ${out})
endforeach()

add_executable(ar-view main.cpp viewer_app.cpp viewer_vk.cpp composite.cpp orbit_camera.cpp input_script.cpp
               ${AR_VIEWER_SHADER_HEADERS})
target_include_directories(ar-view PRIVATE ${AR_VIEWER_SHADER_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
# Not apparent_relief itself: its build flags (VK_NO_PROTOTYPES, the volk renaming) must not
# reach units that call the loader; the two libraries bring it as a link dependency.
target_link_libraries(ar-view PRIVATE ar_viewer_core ar_viewer_anim CLI11::CLI11
                      PkgConfig::AR_IMGUI PkgConfig::AR_GLFW Vulkan::Vulkan)
target_compile_options(ar-view PRIVATE ${AR_WARNINGS})
ar_keep_libraries_loaded(ar-view)
