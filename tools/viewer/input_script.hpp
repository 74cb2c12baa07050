#pragma once
/// @file input_script.hpp
/// ar-view's input events, from the window (GLFW callbacks) or from a script file, and the
/// script parser. Both sources feed the same queue and the same handlers, so a scripted run
/// exercises exactly the code a person's mouse does.
///
/// Script format: one event per line, `#` starts a comment, blank lines are ignored.
///   <t> move <x> <y>           cursor to window pixel (x right, y down); or
///   <t> move @arm <u> <v>      a point of the ARM panel (u right = k1, v down), or
///   <t> move @view <fx> <fy>   a fraction of the window (0..1)
///   <t> down <button>          left | right | middle
///   <t> up <button>
///   <t> scroll <dy>            wheel steps (positive: zoom in)
///   <t> key <name> [ctrl] [shift]   press and release: a..z, 0..9, tab, space, escape, f1..f12
///   <t> resize <w> <h>         sets the window size (a zero-size swapchain for 0 0)
///   <t> iconify | restore      as the window manager's minimise / restore
///   <t> drop <path>            as a file dropped on the window
///   <t> set <name> <value>     a parameter, as the control panel would set it (see --help-params)
///   <t> screenshot <path>      the next presented frame, as a PNG
///   <t> lose-device            the next submit reports VK_ERROR_DEVICE_LOST (fault injection)
///   <t> quit
/// t is seconds on the viewer's clock; a scripted run advances the clock by a fixed step per
/// frame (--script-fps), so a script replays identically however fast the machine is.

#include <cstdint>
#include <string>
#include <vector>

namespace arview {

enum class EventType {
  MouseMove, MouseDown, MouseUp, Scroll, Key, Char, Resize, Iconify, Restore, Drop, Set, Screenshot,
  LoseDevice, Quit
};

enum class Anchor { Window, Arm, View };

struct InputEvent {
  double time = 0.0;          ///< script time; 0 for window events (applied at once)
  EventType type = EventType::Quit;
  Anchor anchor = Anchor::Window;
  double x = 0.0, y = 0.0;    ///< move: position; scroll: y = steps; resize: x = w, y = h
  int button = 0;             ///< 0 left, 1 right, 2 middle
  int key = 0;                ///< GLFW key code
  bool ctrl = false, shift = false;
  bool press = true;          ///< key events from the window: press or release
  unsigned codepoint = 0;     ///< Char
  std::string text;           ///< drop/screenshot path; set: name
  std::string value;          ///< set: value
  int line = 0;               ///< script line, for messages
};

/// Parses a script; on error returns false with `error` naming the line.
bool parseScript(const std::string& path, std::vector<InputEvent>& events, std::string& error);

/// GLFW key code of a script key name, or -1.
int keyFromName(const std::string& name);

}  // namespace arview
