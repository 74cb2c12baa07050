#pragma once
/// @file viewer_app.hpp
/// ar-view: the module's first interactive host. A GLFW window with a Vulkan swapchain on
/// the viewer's own device, handed to the module through the C ABI (apparent_relief.h); the
/// module records the G-buffer, the descriptor and the chosen style (or an intermediate
/// channel) into the viewer's command buffer, the viewer draws the result and a Dear ImGui
/// control panel over it, and presents.
///
/// Threads: mesh loading and view creation (pipeline compilation) run on a worker thread;
/// while one runs the main thread keeps drawing the last image and the panel, and makes no
/// module call (an ArContext is used by one thread at a time).

#include <string>

namespace arview {

struct ViewerOptions {
  std::string mesh;              ///< empty: the module's procedural default (a torus) is not offered; the built-in sphere
  std::string style = "cel";
  std::string arm;               ///< built-in name or PNG/EXR; empty: the style default
  std::string xtoon;
  std::string deviceName;
  bool validate = false;
  int width = 1280, height = 800;
  std::string screenshot;        ///< written after `frames` frames, then the viewer exits
  int frames = 0;                ///< 0: run until the window closes (or the script quits)
  std::string script;
  double scriptFps = 30.0;       ///< clock step per frame of a scripted run
  bool hideUi = false;
  std::string animation;         ///< glTF animation name or index (default: the first)
};

/// Runs the viewer; returns the process exit code (0 ok, 1 error, 2 usage, 3 device lost,
/// 4 validation messages seen with --validate).
int runViewer(const ViewerOptions& options);

}  // namespace arview
