// ar-view — the interactive viewer: a window on the module's plugin API with live parameters,
// focus-follows-cursor LOD, intermediate channels and an ARM you paint.
//
//   ar-view [MESH] [--style cel] [--arm NAME|FILE] [--validate]
//   ar-view MESH --script input.txt --hide-ui          (tests: scripted input, screenshots)
//   ar-view MESH --frames 10 --screenshot shot.png
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "viewer_app.hpp"

int main(int argc, char** argv) {
  arview::ViewerOptions o;
  CLI::App app{"ar-view: interactive Apparent Relief viewer (a host of the module's C API)"};
  app.add_option("mesh", o.mesh, "glTF 2.0 (.gltf/.glb, animated or not), OBJ, PLY, OFF or STL; default: the built-in scene");
  app.add_option("--style", o.style, "cel, cartoon, minimal, exaggerated or descriptor")->capture_default_str();
  app.add_option("--arm", o.arm, "the ARM to start painting from: a built-in name or a PNG/EXR file");
  app.add_option("--xtoon", o.xtoon, "X-Toon texture: a built-in name or a PNG/EXR file");
  app.add_option("--animation", o.animation, "glTF animation name or index (default: the first)");
  app.add_option("--device", o.deviceName, "use the Vulkan device whose name contains this");
  app.add_flag("--validate", o.validate, "Khronos validation with synchronization validation; exit 4 on any message");
  app.add_option("--width", o.width, "window width")->check(CLI::Range(64, 8192))->capture_default_str();
  app.add_option("--height", o.height, "window height")->check(CLI::Range(64, 8192))->capture_default_str();
  app.add_option("--frames", o.frames, "exit after this many drawn frames (counted once the mesh is shown)")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--screenshot", o.screenshot, "PNG of the last frame (with --frames)");
  app.add_option("--script", o.script, "timed input events (see docs/VIEWER.md); the clock steps 1/--script-fps per frame");
  app.add_option("--script-fps", o.scriptFps, "clock step of a scripted run")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  app.add_flag("--hide-ui", o.hideUi, "start with the control panels hidden (tab toggles them)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!o.screenshot.empty() && o.frames == 0 && o.script.empty()) {
    std::fprintf(stderr, "ar-view: --screenshot needs --frames N (or a script with screenshot events)\n");
    return 2;
  }
  return arview::runViewer(o);
}
