#include "input_script.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace arview {

int keyFromName(const std::string& raw) {
  std::string n = raw;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (n.size() == 1 && n[0] >= 'a' && n[0] <= 'z') return GLFW_KEY_A + (n[0] - 'a');
  if (n.size() == 1 && n[0] >= '0' && n[0] <= '9') return GLFW_KEY_0 + (n[0] - '0');
  if (n == "tab") return GLFW_KEY_TAB;
  if (n == "space") return GLFW_KEY_SPACE;
  if (n == "escape" || n == "esc") return GLFW_KEY_ESCAPE;
  if (n == "enter") return GLFW_KEY_ENTER;
  if (n == "left") return GLFW_KEY_LEFT;
  if (n == "right") return GLFW_KEY_RIGHT;
  if (n.size() >= 2 && n[0] == 'f') {
    try {
      const int f = std::stoi(n.substr(1));
      if (f >= 1 && f <= 12) return GLFW_KEY_F1 + f - 1;
    } catch (...) {
    }
  }
  return -1;
}

namespace {

int buttonFromName(const std::string& n) {
  if (n == "left") return 0;
  if (n == "right") return 1;
  if (n == "middle") return 2;
  return -1;
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

bool parseScript(const std::string& path, std::vector<InputEvent>& events, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open script '" + path + "'";
    return false;
  }
  std::string line;
  int lineNo = 0;
  double last = 0.0;
  auto fail = [&](const std::string& why) {
    error = path + ":" + std::to_string(lineNo) + ": " + why;
    return false;
  };
  while (std::getline(in, line)) {
    ++lineNo;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    std::string timeText, verb;
    if (!(ss >> timeText)) continue;
    InputEvent e;
    e.line = lineNo;
    try {
      size_t used = 0;
      e.time = std::stod(timeText, &used);
      if (used != timeText.size() || !finite(e.time) || e.time < 0.0) return fail("bad time '" + timeText + "'");
    } catch (...) {
      return fail("a line starts with its time in seconds, not '" + timeText + "'");
    }
    if (e.time < last) return fail("times must not decrease");
    last = e.time;
    if (!(ss >> verb)) return fail("missing event after the time");
    auto number = [&](double& v) { return bool(ss >> v) && finite(v); };
    if (verb == "move") {
      std::string first;
      if (!(ss >> first)) return fail("move needs a position");
      if (first == "@arm" || first == "@view") {
        e.anchor = first == "@arm" ? Anchor::Arm : Anchor::View;
        if (!number(e.x) || !number(e.y)) return fail("move " + first + " needs two numbers");
      } else {
        try {
          e.x = std::stod(first);
        } catch (...) {
          return fail("move needs x y, @arm u v or @view fx fy");
        }
        if (!number(e.y)) return fail("move needs x y");
      }
      e.type = EventType::MouseMove;
    } else if (verb == "down" || verb == "up") {
      std::string b;
      ss >> b;
      e.button = buttonFromName(b);
      if (e.button < 0) return fail("button must be left, right or middle");
      e.type = verb == "down" ? EventType::MouseDown : EventType::MouseUp;
    } else if (verb == "scroll") {
      if (!number(e.y)) return fail("scroll needs a number of steps");
      e.type = EventType::Scroll;
    } else if (verb == "key") {
      std::string k, mod;
      ss >> k;
      e.key = keyFromName(k);
      if (e.key < 0) return fail("unknown key '" + k + "'");
      while (ss >> mod) {
        if (mod == "ctrl") e.ctrl = true;
        else if (mod == "shift") e.shift = true;
        else return fail("unknown modifier '" + mod + "' (ctrl, shift)");
      }
      e.type = EventType::Key;
    } else if (verb == "resize") {
      if (!number(e.x) || !number(e.y) || e.x < 0 || e.y < 0 || e.x > 16384 || e.y > 16384)
        return fail("resize needs a width and a height in [0, 16384]");
      e.type = EventType::Resize;
    } else if (verb == "iconify") {
      e.type = EventType::Iconify;
    } else if (verb == "restore") {
      e.type = EventType::Restore;
    } else if (verb == "drop" || verb == "screenshot") {
      std::getline(ss >> std::ws, e.text);
      while (!e.text.empty() && std::isspace(static_cast<unsigned char>(e.text.back()))) e.text.pop_back();
      if (e.text.empty()) return fail(verb + " needs a path");
      e.type = verb == "drop" ? EventType::Drop : EventType::Screenshot;
    } else if (verb == "set") {
      if (!(ss >> e.text)) return fail("set needs a name and a value");
      std::getline(ss >> std::ws, e.value);
      while (!e.value.empty() && std::isspace(static_cast<unsigned char>(e.value.back()))) e.value.pop_back();
      if (e.value.empty()) return fail("set " + e.text + " needs a value");
      e.type = EventType::Set;
    } else if (verb == "lose-device") {
      e.type = EventType::LoseDevice;
    } else if (verb == "quit") {
      e.type = EventType::Quit;
    } else {
      return fail("unknown event '" + verb + "'");
    }
    // Paths in a script are relative to the script's folder.
    const bool pathValue = e.type == EventType::Set && (e.text == "arm.save" || e.text == "arm.load");
    std::string& p = pathValue ? e.value : e.text;
    if ((e.type == EventType::Drop || e.type == EventType::Screenshot || pathValue) && !p.empty() &&
        std::filesystem::path(p).is_relative())
      p = (std::filesystem::path(path).parent_path() / p).string();
    events.push_back(std::move(e));
  }
  return true;
}

}  // namespace arview
