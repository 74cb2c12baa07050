#include "engine/mesh/mesh_parsers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

namespace ar::meshparse {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// A number token: optional '+' (from_chars refuses it), then what from_chars accepts
// (including nan and inf, which the callers turn into non-finite vertices).
bool parseDouble(std::string_view t, double& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  if (t.empty() || t[0] == '+' || (t[0] == '-' && t.size() > 1 && t[1] == '+')) return false;
  auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow or underflow: from_chars leaves `out` untouched; infinities and zero are
    // what the text means.
    const bool neg = t[0] == '-';
    size_t e = t.find_first_of("eE");
    const bool tiny = e != std::string_view::npos && e + 1 < t.size() && t[e + 1] == '-';
    out = tiny ? 0.0 : (neg ? -HUGE_VAL : HUGE_VAL);
    return r.ptr == t.data() + t.size();
  }
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool parseInt(std::string_view t, long long& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  if (t.empty() || t[0] == '+') return false;
  auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

float toFloat(double d) {
  if (std::isnan(d)) return kNaN;
  if (d > double(std::numeric_limits<float>::max())) return HUGE_VALF;
  if (d < -double(std::numeric_limits<float>::max())) return -HUGE_VALF;
  return float(d);
}

// An index value (any numeric type) as a vertex index, kBadIndex when it is negative, not
// an integer or too large.
uint32_t toIndex(double d) {
  if (!(d >= 0.0) || d >= double(kBadIndex) || d != std::floor(d)) return kBadIndex;
  return uint32_t(d);
}

// Whitespace-separated tokens over a buffer, with line awareness.
struct Tokens {
  std::string_view s;
  size_t pos = 0;
  explicit Tokens(std::string_view text, size_t start = 0) : s(text), pos(start) {}
  bool next(std::string_view& t) {
    while (pos < s.size() && isSpace(s[pos])) ++pos;
    if (pos >= s.size()) return false;
    size_t b = pos;
    while (pos < s.size() && !isSpace(s[pos])) ++pos;
    t = s.substr(b, pos - b);
    return true;
  }
  // The next token on the current line only.
  bool nextOnLine(std::string_view& t) {
    while (pos < s.size() && isSpace(s[pos]) && s[pos] != '\n') ++pos;
    if (pos >= s.size() || s[pos] == '\n') return false;
    return next(t);
  }
  void skipLine() {
    while (pos < s.size() && s[pos] != '\n') ++pos;
  }
  size_t remaining() const { return pos < s.size() ? s.size() - pos : 0; }
};

Error malformed(const char* format, const std::string& path, const std::string& why) {
  return makeError(ErrorCode::ParseError, std::string("malformed ") + format + " '" + path + "': " + why);
}

std::string_view trimLine(std::string_view line) {
  while (!line.empty() && isSpace(line.back())) line.remove_suffix(1);
  while (!line.empty() && isSpace(line.front())) line.remove_prefix(1);
  return line;
}

// ---------------------------------------------------------------------------------------
// OBJ

// One face corner "v", "v/vt", "v//vn" or "v/vt/vn"; indices 1-based, negative relative.
bool objCorner(std::string_view tok, size_t vertices, size_t normals, uint32_t& v, uint32_t& n) {
  n = kBadIndex;
  std::string_view parts[3];
  int k = 0;
  size_t b = 0;
  for (size_t i = 0; i <= tok.size(); ++i) {
    if (i == tok.size() || tok[i] == '/') {
      if (k >= 3) return false;
      parts[k++] = tok.substr(b, i - b);
      b = i + 1;
    }
  }
  auto resolve = [](std::string_view t, size_t count, uint32_t& out) {
    long long x = 0;
    if (!parseInt(t, x) || x == 0) return false;
    if (x < 0) {
      if (x < -(long long)count) return false;
      out = uint32_t((long long)count + x);
    } else {
      if (x > (long long)kBadIndex - 1) return false;
      out = uint32_t(x - 1);  // forward references are resolved (and range-checked) later
    }
    return true;
  };
  if (!resolve(parts[0], vertices, v)) return false;
  if (k >= 2 && !parts[1].empty()) {  // texture coordinate: syntax only
    long long x = 0;
    if (!parseInt(parts[1], x)) return false;
  }
  if (k == 3 && !parts[2].empty()) {
    uint32_t ni = 0;
    if (!resolve(parts[2], normals, ni)) return false;
    if (ni < normals) n = ni;  // a normal that does not exist is ignored
  }
  return true;
}

} // namespace

Result<PolygonSoup> parseObj(std::string_view data, const std::string& path) {
  PolygonSoup soup;
  std::vector<glm::vec3> fileNormals;
  std::vector<uint32_t> cornerNormal;  // per corner: file normal index or kBadIndex
  bool anyNormal = false;
  size_t pos = 0;
  while (pos < data.size()) {
    size_t e = data.find('\n', pos);
    if (e == std::string_view::npos) e = data.size();
    std::string_view line = data.substr(pos, e - pos);
    pos = e + 1;
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    Tokens t(line);
    std::string_view key;
    if (!t.next(key)) continue;
    if (key == "v" || key == "vn") {
      double c[3];
      bool ok = true;
      for (double& x : c) {
        std::string_view tok;
        ok = ok && t.next(tok) && parseDouble(tok, x);
      }
      if (key == "v") {
        if (soup.positions.size() >= kBadIndex - 1) return malformed("OBJ", path, "too many vertices");
        if (!ok) ++soup.malformedVertices;
        soup.positions.push_back(ok ? glm::vec3(toFloat(c[0]), toFloat(c[1]), toFloat(c[2])) : glm::vec3(kNaN));
      } else {
        fileNormals.push_back(ok ? glm::vec3(toFloat(c[0]), toFloat(c[1]), toFloat(c[2])) : glm::vec3(0.0f));
      }
    } else if (key == "f") {
      soup.beginFace();
      std::string_view tok;
      while (t.next(tok)) {
        uint32_t v = kBadIndex, n = kBadIndex;
        if (!objCorner(tok, soup.positions.size(), fileNormals.size(), v, n)) v = kBadIndex, n = kBadIndex;
        soup.corners.push_back(v);
        cornerNormal.push_back(n);
        anyNormal = anyNormal || n != kBadIndex;
      }
      soup.endFace();
    }
    // vt, l, p, o, g, s, usemtl, mtllib and unknown statements: ignored.
  }
  if (anyNormal) {
    soup.normals.assign(soup.positions.size(), glm::vec3(0.0f));
    for (size_t i = 0; i < soup.corners.size(); ++i)
      if (cornerNormal[i] != kBadIndex && soup.corners[i] < soup.positions.size())
        soup.normals[soup.corners[i]] = fileNormals[cornerNormal[i]];
  }
  soup.declaredVertices = uint32_t(soup.positions.size());
  return soup;
}

// ---------------------------------------------------------------------------------------
// PLY

namespace {

enum class PlyType { None, I8, U8, I16, U16, I32, U32, F32, F64 };

PlyType plyType(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::I8;
  if (t == "uchar" || t == "uint8") return PlyType::U8;
  if (t == "short" || t == "int16") return PlyType::I16;
  if (t == "ushort" || t == "uint16") return PlyType::U16;
  if (t == "int" || t == "int32") return PlyType::I32;
  if (t == "uint" || t == "uint32") return PlyType::U32;
  if (t == "float" || t == "float32") return PlyType::F32;
  if (t == "double" || t == "float64") return PlyType::F64;
  return PlyType::None;
}

size_t plySize(PlyType t) {
  switch (t) {
    case PlyType::I8: case PlyType::U8: return 1;
    case PlyType::I16: case PlyType::U16: return 2;
    case PlyType::I32: case PlyType::U32: case PlyType::F32: return 4;
    case PlyType::F64: return 8;
    default: return 0;
  }
}

bool plyIsInteger(PlyType t) { return t != PlyType::F32 && t != PlyType::F64 && t != PlyType::None; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::None, countType = PlyType::None;
  bool list = false;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

double readBinary(const unsigned char* p, PlyType t, bool big) {
  unsigned char b[8] = {};
  const size_t n = std::min<size_t>(plySize(t), sizeof b);
  for (size_t i = 0; i < n; ++i) b[i] = big ? p[n - 1 - i] : p[i];
  switch (t) {
    case PlyType::I8: return double(int8_t(b[0]));
    case PlyType::U8: return double(b[0]);
    case PlyType::I16: { int16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::U16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::I32: { int32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::U32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::F32: { float v; std::memcpy(&v, b, 4); return v; }
    case PlyType::F64: { double v; std::memcpy(&v, b, 8); return v; }
    default: return 0.0;
  }
}

// Reads one PLY body, value by value, in either encoding.
struct PlyBody {
  std::string_view data;
  size_t pos = 0;
  bool ascii = true, big = false;
  Tokens tok{std::string_view()};

  size_t remaining() const { return ascii ? tok.remaining() : data.size() - pos; }
  // false when the data ends or a token is not a number
  bool value(PlyType t, double& out) {
    if (ascii) {
      std::string_view s;
      return tok.next(s) && parseDouble(s, out);
    }
    const size_t n = plySize(t);
    if (data.size() - pos < n) return false;
    out = readBinary(reinterpret_cast<const unsigned char*>(data.data() + pos), t, big);
    pos += n;
    return true;
  }
};

} // namespace

Result<PolygonSoup> parsePly(std::string_view data, const std::string& path) {
  auto bad = [&](const std::string& why) { return malformed("PLY", path, why); };
  constexpr size_t kMaxHeader = size_t(1) << 20;
  // Header: printable lines up to end_header.
  size_t pos = 0, body = std::string_view::npos;
  std::vector<PlyElement> elements;
  std::string format;
  bool first = true;
  while (pos < data.size() && pos < kMaxHeader) {
    size_t e = data.find('\n', pos);
    if (e == std::string_view::npos) break;
    std::string_view raw = data.substr(pos, e - pos);
    const size_t lineStart = pos;
    pos = e + 1;
    for (char c : raw)
      if ((unsigned char)c < 0x20 && c != '\t' && c != '\r')
        return bad("control character in the header (line at byte " + std::to_string(lineStart) + ")");
    std::string_view line = trimLine(raw);
    if (first) {
      if (line != "ply") return bad("no 'ply' magic");
      first = false;
      continue;
    }
    Tokens t(line);
    std::string_view key;
    if (!t.next(key)) continue;
    if (key == "end_header") {
      body = pos;
      break;
    }
    if (key == "comment" || key == "obj_info") continue;
    std::vector<std::string_view> w;
    for (std::string_view s; t.next(s);) w.push_back(s);
    if (key == "format") {
      if (w.empty() || !format.empty()) return bad("bad or repeated format line");
      format = std::string(w[0]);
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        return bad("unknown format '" + format + "'");
    } else if (key == "element") {
      long long count = -1;
      if (w.size() != 2 || !parseInt(w[1], count) || count < 0)
        return bad("element '" + (w.empty() ? std::string() : std::string(w[0])) + "' has no valid count");
      if (elements.size() >= 1024) return bad("too many elements");
      elements.push_back({std::string(w[0]), uint64_t(count), {}});
    } else if (key == "property") {
      if (elements.empty()) return bad("property before any element");
      if (elements.back().props.size() >= 1024) return bad("too many properties");
      PlyProperty p;
      if (!w.empty() && w[0] == "list") {
        if (w.size() != 4) return bad("bad list property line");
        p.list = true;
        p.countType = plyType(w[1]);
        p.type = plyType(w[2]);
        p.name = std::string(w[3]);
        if (!plyIsInteger(p.countType)) return bad("list count type must be an integer type");
      } else {
        if (w.size() != 2) return bad("bad property line");
        p.type = plyType(w[0]);
        p.name = std::string(w[1]);
      }
      if (p.type == PlyType::None) return bad("unknown property type in '" + std::string(line) + "'");
      elements.back().props.push_back(p);
    } else {
      return bad("unknown header line '" + std::string(line.substr(0, 40)) + "'");
    }
  }
  if (first) return bad("no 'ply' magic");
  if (body == std::string_view::npos) return bad("no end_header within the first 1 MiB");
  if (format.empty()) return bad("no format line");

  PlyBody in;
  in.data = data;
  in.pos = body;
  in.ascii = format == "ascii";
  in.big = format == "binary_big_endian";
  in.tok = Tokens(data, body);

  // Every count against what the file can hold: binary needs the fixed bytes of each
  // element, ASCII at least two bytes (a digit and a separator) per value.
  {
    const uint64_t avail = data.size() - body + 1;
    uint64_t need = 0;
    for (const auto& el : elements) {
      uint64_t per = 0;
      for (const auto& p : el.props) per += in.ascii ? 2 : plySize(p.list ? p.countType : p.type);
      if (per == 0) continue;
      if (el.count > avail / per || need + el.count * per > avail)
        return bad("element '" + el.name + "' declares " + std::to_string(el.count) + " entries, more than the file's " +
                   std::to_string(data.size() - body) + " bytes of data can hold");
      need += el.count * per;
    }
  }

  PolygonSoup soup;
  bool haveVertices = false;
  for (const auto& el : elements) {
    if (el.props.empty()) continue;  // occupies no bytes, whatever its count
    const bool isVertex = el.name == "vertex" && !haveVertices;
    const bool isFace = el.name == "face";
    const bool isStrip = el.name == "tristrips";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ilist = -1;
    for (size_t k = 0; k < el.props.size(); ++k) {
      const auto& p = el.props[k];
      if (isVertex && !p.list) {
        if (p.name == "x") ix = int(k);
        if (p.name == "y") iy = int(k);
        if (p.name == "z") iz = int(k);
        if (p.name == "nx") inx = int(k);
        if (p.name == "ny") iny = int(k);
        if (p.name == "nz") inz = int(k);
      }
      if ((isFace || isStrip) && p.list && ilist < 0 && (p.name == "vertex_indices" || p.name == "vertex_index"))
        ilist = int(k);
    }
    if (isVertex) {
      if (ix < 0 || iy < 0 || iz < 0) return bad("the vertex element has no x, y and z properties");
      if (el.count >= kBadIndex) return bad("too many vertices");
      haveVertices = true;
      soup.positions.reserve(size_t(el.count));
    }
    const bool normals = isVertex && inx >= 0 && iny >= 0 && inz >= 0;
    if (normals) soup.normals.reserve(size_t(el.count));
    std::vector<double> values(el.props.size(), 0.0);
    std::vector<uint32_t> strip;
    for (uint64_t i = 0; i < el.count; ++i) {
      for (size_t k = 0; k < el.props.size(); ++k) {
        const auto& p = el.props[k];
        if (!p.list) {
          if (!in.value(p.type, values[k])) return bad("truncated or non-numeric data in element '" + el.name + "'");
          continue;
        }
        double countValue = 0;
        if (!in.value(p.countType, countValue)) return bad("truncated data in element '" + el.name + "'");
        if (!(countValue >= 0) || countValue != std::floor(countValue)) return bad("bad list length in element '" + el.name + "'");
        const uint64_t remainingBytes = in.remaining();
        const uint64_t itemBytes = in.ascii ? 2 : plySize(p.type);
        if (countValue > double(remainingBytes / itemBytes + 1))
          return bad("list length " + std::to_string(uint64_t(countValue)) + " exceeds the file");
        const size_t n = size_t(countValue);
        const bool keep = int(k) == ilist;
        if (keep && isFace) soup.beginFace();
        if (keep && isStrip) strip.clear();
        for (size_t j = 0; j < n; ++j) {
          double v = 0;
          if (!in.value(p.type, v)) return bad("truncated list in element '" + el.name + "'");
          if (!keep) continue;
          if (isFace) soup.corners.push_back(toIndex(v));
          else strip.push_back(v == -1.0 ? kBadIndex - 1 : toIndex(v));  // kBadIndex - 1: restart
        }
        if (keep && isFace) soup.endFace();
        if (keep && isStrip) {
          // Triangles of each run between restarts, alternating winding; the repeated-vertex
          // triangles that stitch strips together are skipped.
          size_t runStart = 0;
          for (size_t j = 0; j <= strip.size(); ++j) {
            if (j < strip.size() && strip[j] != kBadIndex - 1) continue;
            for (size_t a = runStart; a + 2 < j; ++a) {
              uint32_t t0 = strip[a], t1 = strip[a + 1], t2 = strip[a + 2];
              if ((a - runStart) % 2) std::swap(t0, t1);
              if (t0 != kBadIndex && (t0 == t1 || t1 == t2 || t0 == t2)) continue;
              soup.beginFace();
              soup.corners.insert(soup.corners.end(), {t0, t1, t2});
              soup.endFace();
            }
            runStart = j + 1;
          }
        }
      }
      if (isVertex) {
        soup.positions.emplace_back(toFloat(values[size_t(ix)]), toFloat(values[size_t(iy)]), toFloat(values[size_t(iz)]));
        if (normals)
          soup.normals.emplace_back(toFloat(values[size_t(inx)]), toFloat(values[size_t(iny)]), toFloat(values[size_t(inz)]));
      }
    }
  }
  if (!haveVertices) return bad("no vertex element");
  soup.declaredVertices = uint32_t(soup.positions.size());
  return soup;
}

// ---------------------------------------------------------------------------------------
// OFF

namespace {

uint32_t be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

} // namespace

Result<PolygonSoup> parseOff(std::string_view data, const std::string& path) {
  auto bad = [&](const std::string& why) { return malformed("OFF", path, why); };
  // Header keyword [ST][C][N][4][n]OFF, after comments and blank lines.
  std::string clean;  // the text with comments blanked (same offsets)
  clean.assign(data.data(), data.size());
  Tokens t(clean);
  std::string_view key;
  {
    // Blank comments only up to the header keyword for now: binary data must stay intact.
    size_t p = 0;
    while (p < clean.size()) {
      while (p < clean.size() && isSpace(clean[p])) ++p;
      if (p < clean.size() && clean[p] == '#') {
        while (p < clean.size() && clean[p] != '\n') clean[p++] = ' ';
        continue;
      }
      break;
    }
  }
  if (!t.next(key)) return bad("no OFF header");
  bool st = false, color = false, normals = false, four = false, ndim = false;
  {
    std::string_view k = key;
    if (k.substr(0, 2) == "ST") st = true, k.remove_prefix(2);
    if (k.substr(0, 1) == "C") color = true, k.remove_prefix(1);
    if (k.substr(0, 1) == "N") normals = true, k.remove_prefix(1);
    if (k.substr(0, 1) == "4") four = true, k.remove_prefix(1);
    if (k.substr(0, 1) == "n") ndim = true, k.remove_prefix(1);
    if (k != "OFF") return bad("no OFF header");
  }
  std::string_view word;
  const size_t afterKey = t.pos;
  bool binary = false;
  if (t.nextOnLine(word) && word == "BINARY") binary = true;
  else t.pos = afterKey;

  PolygonSoup soup;
  if (binary) {
    if (ndim || four) return bad("binary OFF of other dimensions is not supported");
    t.skipLine();
    size_t p = t.pos + 1;
    const auto* u = reinterpret_cast<const unsigned char*>(data.data());
    auto need = [&](uint64_t bytes) { return p <= data.size() && data.size() - p >= bytes; };
    if (!need(12)) return bad("truncated binary header");
    const uint64_t nv = be32(u + p), nf = be32(u + p + 4);
    p += 12;
    const uint64_t floatsPerVertex = 3 + (normals ? 3 : 0) + (color ? 4 : 0) + (st ? 2 : 0);
    if (nv >= kBadIndex || !need(nv * floatsPerVertex * 4)) return bad("declares more vertices than the file holds");
    if (nf > (data.size() - p) / 8) return bad("declares more faces than the file holds");
    soup.positions.reserve(size_t(nv));
    auto f32 = [&](size_t at) {
      uint32_t b = be32(u + at);
      float f;
      std::memcpy(&f, &b, 4);
      return f;
    };
    for (uint64_t v = 0; v < nv; ++v, p += size_t(floatsPerVertex) * 4) {
      soup.positions.emplace_back(f32(p), f32(p + 4), f32(p + 8));
      if (normals) soup.normals.emplace_back(f32(p + 12), f32(p + 16), f32(p + 20));
    }
    for (uint64_t f = 0; f < nf; ++f) {
      if (!need(4)) return bad("truncated face data");
      const uint64_t k = be32(u + p);
      p += 4;
      if (!need(k * 4 + 4)) return bad("truncated face data");
      soup.beginFace();
      for (uint64_t i = 0; i < k; ++i, p += 4) {
        const int32_t idx = int32_t(be32(u + p));
        soup.corners.push_back(idx < 0 ? kBadIndex : uint32_t(idx));
      }
      soup.endFace();
      const uint64_t nc = be32(u + p);
      p += 4;
      if (nc > 4 || !need(nc * 4)) return bad("bad face colour count");
      p += size_t(nc) * 4;
    }
    soup.declaredVertices = uint32_t(soup.positions.size());
    return soup;
  }

  // ASCII: blank every comment.
  for (size_t p = t.pos; p < clean.size(); ++p)
    if (clean[p] == '#')
      while (p < clean.size() && clean[p] != '\n') clean[p++] = ' ';
  long long dim = 3;
  if (ndim) {
    std::string_view d;
    if (!t.next(d) || !parseInt(d, dim)) return bad("no dimension after nOFF");
    if (dim != 3) return bad("only 3-dimensional OFF files are supported, not " + std::string(d));
  }
  std::string_view a, b;
  long long nv = -1, nf = -1, ne = 0;
  if (!t.next(a) || !t.next(b) || !parseInt(a, nv) || !parseInt(b, nf) || nv < 0 || nf < 0)
    return bad("bad vertex/face counts");
  {
    const size_t save = t.pos;
    std::string_view c;
    if (!t.nextOnLine(c) || !parseInt(c, ne)) t.pos = save;  // the edge count is optional
    t.skipLine();
  }
  const size_t coords = size_t(dim) + (four ? 1 : 0);
  const size_t perVertex = coords + (normals ? 3 : 0);
  const uint64_t avail = t.remaining() + 1;
  if (uint64_t(nv) >= kBadIndex || uint64_t(nv) > avail / (2 * perVertex))
    return bad("declares " + std::to_string(nv) + " vertices, more than the file can hold");
  if (uint64_t(nf) > avail / 2) return bad("declares " + std::to_string(nf) + " faces, more than the file can hold");
  const bool skipRest = color || st;
  soup.positions.reserve(size_t(nv));
  for (long long v = 0; v < nv; ++v) {
    double x[7] = {0, 0, 0, 1, 0, 0, 0};
    for (size_t k = 0; k < perVertex; ++k) {
      std::string_view s;
      if (!t.next(s)) return bad("truncated (fewer vertices than declared)");
      if (!parseDouble(s, x[k])) return bad("bad vertex value '" + std::string(s.substr(0, 20)) + "'");
    }
    if (four) {
      const double w = x[3];
      for (int k = 0; k < 3; ++k) x[k] = w != 0.0 ? x[k] / w : std::nan("");
    }
    soup.positions.emplace_back(toFloat(x[0]), toFloat(x[1]), toFloat(x[2]));
    if (normals) {
      const size_t o = coords;
      soup.normals.emplace_back(toFloat(x[o]), toFloat(x[o + 1]), toFloat(x[o + 2]));
    }
    if (skipRest) t.skipLine();
  }
  for (long long f = 0; f < nf; ++f) {
    std::string_view s;
    long long k = -1;
    if (!t.next(s)) return bad("truncated (fewer faces than declared)");
    if (!parseInt(s, k) || k < 0) return bad("bad face size '" + std::string(s.substr(0, 20)) + "'");
    if (uint64_t(k) > t.remaining() / 2 + 1) return bad("truncated face");
    soup.beginFace();
    for (long long i = 0; i < k; ++i) {
      long long idx = -1;
      if (!t.next(s)) return bad("truncated face");
      if (!parseInt(s, idx)) return bad("bad face index '" + std::string(s.substr(0, 20)) + "'");
      soup.corners.push_back(idx < 0 || idx >= (long long)kBadIndex ? kBadIndex : uint32_t(idx));
    }
    soup.endFace();
    t.skipLine();  // face colours
  }
  soup.declaredVertices = uint32_t(soup.positions.size());
  return soup;
}

// ---------------------------------------------------------------------------------------
// STL

namespace {

struct PositionKey {
  uint32_t b[3];
  bool operator==(const PositionKey& o) const { return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2]; }
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t x : k.b) h = (h ^ x) * 1099511628211ull;
    return size_t(h ^ (h >> 29));
  }
};

// Corners with bit-identical positions (+0 and -0 alike) become one vertex.
struct Welder {
  PolygonSoup& soup;
  std::unordered_map<PositionKey, uint32_t, PositionHash> map;
  uint32_t add(glm::vec3 p) {
    PositionKey k;
    for (int i = 0; i < 3; ++i) {
      float f = p[i] == 0.0f ? 0.0f : p[i];
      std::memcpy(&k.b[i], &f, 4);
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      soup.positions.push_back(p);  // never merged: each is its own unreadable vertex
      return uint32_t(soup.positions.size() - 1);
    }
    auto [it, inserted] = map.try_emplace(k, uint32_t(soup.positions.size()));
    if (inserted) soup.positions.push_back(p);
    return it->second;
  }
};

} // namespace

Result<PolygonSoup> parseStl(std::string_view data, const std::string& path) {
  auto bad = [&](const std::string& why) { return malformed("STL", path, why); };
  uint32_t n = 0;
  if (data.size() >= 84) std::memcpy(&n, data.data() + 80, 4);
  const bool binarySize = data.size() >= 84 && uint64_t(data.size()) >= 84 + 50 * uint64_t(n) &&
                          uint64_t(data.size()) <= 84 + 50 * uint64_t(n) + 512;
  PolygonSoup soup;
  Welder weld{soup, {}};
  if (data.substr(0, 5) == "solid" && !binarySize) {
    Tokens t(data);
    t.skipLine();  // the solid's name may be any text
    std::string_view s;
    size_t facets = 0, endfacets = 0;
    bool endsolid = false, inFacet = false;
    std::vector<glm::vec3> corners;
    while (t.next(s)) {
      if (s == "facet") {
        if (inFacet) return bad("facet inside a facet");
        inFacet = true;
        ++facets;
        corners.clear();
      } else if (s == "endfacet") {
        if (!inFacet || corners.size() != 3) return bad("a facet without exactly three vertices");
        inFacet = false;
        ++endfacets;
        soup.beginFace();
        for (const auto& c : corners) soup.corners.push_back(weld.add(c));
        soup.endFace();
      } else if (s == "vertex") {
        if (!inFacet || corners.size() >= 3) return bad("a vertex outside a facet or a fourth vertex");
        double c[3];
        for (double& x : c) {
          std::string_view v;
          if (!t.next(v)) return bad("truncated vertex");
          if (!parseDouble(v, x)) {
            x = std::nan("");
            ++soup.malformedVertices;
          }
        }
        corners.emplace_back(toFloat(c[0]), toFloat(c[1]), toFloat(c[2]));
      } else if (s == "endsolid") {
        endsolid = true;
        break;
      }
    }
    if (facets == 0 || facets != endfacets || inFacet || !endsolid) return bad("truncated or incomplete ASCII facets");
    soup.declaredVertices = uint32_t(soup.positions.size());
    return soup;
  }
  if (data.size() < 84) return bad("too short for a binary STL");
  if (!binarySize) return bad("binary STL size does not match its triangle count " + std::to_string(n));
  soup.positions.reserve(std::min<size_t>(size_t(n) * 3, size_t(1) << 24));
  for (uint32_t f = 0; f < n; ++f) {
    const char* p = data.data() + 84 + 50 * size_t(f) + 12;
    soup.beginFace();
    for (int k = 0; k < 3; ++k) {
      float c[3];
      std::memcpy(c, p + 12 * k, 12);
      soup.corners.push_back(weld.add(glm::vec3(c[0], c[1], c[2])));
    }
    soup.endFace();
  }
  soup.declaredVertices = uint32_t(soup.positions.size());
  return soup;
}

// ---------------------------------------------------------------------------------------
// GLB container

Result<void> checkGlb(std::string_view data, const std::string& path) {
  auto bad = [&](const std::string& why) { return malformed("GLB", path, why); };
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, data.data() + at, 4);
    return v;
  };
  if (data.size() < 20) return bad("shorter than a GLB header and one chunk header");
  if (u32(0) != 0x46546C67u) return bad("no 'glTF' magic");
  if (u32(4) != 2) return bad("version " + std::to_string(u32(4)) + " (only 2 is supported)");
  const uint64_t length = u32(8);
  if (length > data.size())
    return bad("header length " + std::to_string(length) + " exceeds the file's " + std::to_string(data.size()) + " bytes");
  if (length < 20) return bad("header length " + std::to_string(length) + " too small");
  uint64_t p = 12;
  int index = 0;
  while (p < length) {
    if (length - p < 8) return bad("truncated chunk header at byte " + std::to_string(p));
    const uint64_t chunkLength = u32(size_t(p)), type = u32(size_t(p + 4));
    p += 8;
    if (chunkLength > length - p)
      return bad("chunk " + std::to_string(index) + " declares " + std::to_string(chunkLength) + " bytes, only " +
                 std::to_string(length - p) + " remain");
    if (index == 0 && type != 0x4E4F534Au) return bad("the first chunk is not JSON");
    if (index == 0 && chunkLength == 0) return bad("empty JSON chunk");
    if (index > 0 && type == 0x4E4F534Au) return bad("a second JSON chunk");
    if (index == 1 && type != 0x004E4942u) return bad("the second chunk is not BIN");
    if (chunkLength % 4) return bad("chunk " + std::to_string(index) + " length is not a multiple of 4");
    p += chunkLength;
    ++index;
  }
  return {};
}

} // namespace ar::meshparse
