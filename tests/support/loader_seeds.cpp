#include "tests/support/loader_seeds.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include "engine/image/exr_writer.hpp"
#include "engine/image/image_io.hpp"

namespace ar::test {

namespace {

const float kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const int kQuads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

std::string num(float f) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", double(f));
  return b;
}

template <typename T>
void put(std::string& s, T v, bool big = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  s.append(b, sizeof(T));
}

std::string plyHeader(const char* format, bool normals, const char* faceElement, const char* countType,
                      const char* indexType, bool extras) {
  std::string h = std::string("ply\nformat ") + format + " 1.0\ncomment seed\n";
  if (extras) h += "element material 1\nproperty uchar red\nproperty list uchar float weights\n";
  h += "element vertex 8\nproperty float x\nproperty double y\nproperty float z\n";
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (extras) h += "property uchar red\nproperty list uchar int extra\n";
  h += std::string("element ") + faceElement + (std::strcmp(faceElement, "face") == 0 ? " 6\n" : " 1\n");
  h += std::string("property list ") + countType + " " + indexType + " vertex_indices\n";
  if (extras) h += "property int flags\n";
  return h + "end_header\n";
}

// Strips of the cube: one strip over the four side faces, restarted for the caps.
const int kStrip[] = {0, 4, 1, 5, 2, 6, 3, 7, 0, 4, -1, 1, 0, 2, 3, -1, 4, 5, 7, 6};

std::string ply(const char* format, bool normals, bool strips, const char* countType, const char* indexType, bool extras) {
  const bool ascii = std::strcmp(format, "ascii") == 0, big = std::strcmp(format, "binary_big_endian") == 0;
  std::string s = plyHeader(format, normals, strips ? "tristrips" : "face", countType, indexType, extras);
  auto count = [&](uint32_t n) {
    if (ascii) s += std::to_string(n) + " ";
    else if (std::strcmp(countType, "uchar") == 0) put<uint8_t>(s, uint8_t(n), big);
    else if (std::strcmp(countType, "int") == 0) put<int32_t>(s, int32_t(n), big);
    else put<uint32_t>(s, n, big);
  };
  auto index = [&](int v) {
    if (ascii) s += std::to_string(v) + " ";
    else if (std::strcmp(indexType, "int") == 0) put<int32_t>(s, v, big);
    else put<uint32_t>(s, uint32_t(v), big);
  };
  if (extras) {
    if (ascii) s += "7 2 0.5 0.5\n";
    else put<uint8_t>(s, 7), put<uint8_t>(s, 2), put<float>(s, 0.5f, big), put<float>(s, 0.5f, big);
  }
  for (const auto& v : kCube) {
    if (ascii) {
      s += num(v[0]) + " " + num(v[1]) + " " + num(v[2]);
      if (normals)
        for (int k = 0; k < 3; ++k) s.append(" ").append(num(v[k] - 0.5f));
      if (extras) s += " 200 1 9";
      s += "\n";
    } else {
      put<float>(s, v[0], big), put<double>(s, double(v[1]), big), put<float>(s, v[2], big);
      if (normals) put<float>(s, v[0] - 0.5f, big), put<float>(s, v[1] - 0.5f, big), put<float>(s, v[2] - 0.5f, big);
      if (extras) put<uint8_t>(s, 200), put<uint8_t>(s, 1), put<int32_t>(s, 9, big);
    }
  }
  if (strips) {
    count(uint32_t(std::size(kStrip)));
    for (int v : kStrip) index(v);
    if (extras) {
      if (ascii) s += "3";
      else put<int32_t>(s, 3, big);
    }
    if (ascii) s += "\n";
  } else {
    for (const auto& q : kQuads) {
      count(4);
      for (int v : q) index(v);
      if (extras) {
        if (ascii) s += "3";
        else put<int32_t>(s, 3, big);
      }
      if (ascii) s += "\n";
    }
  }
  return s;
}

std::string objCube(bool normals, bool negative) {
  std::string s = "# seed\nmtllib none.mtl\no cube\n";
  for (const auto& v : kCube) s += "v " + num(v[0]) + " " + num(v[1]) + " " + num(v[2]) + "\n";
  s += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  if (normals) s += "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 1 0 0\nvn 0 1 0\nvn -1 0 0\n";
  s += "g sides\ns 1\nusemtl m\n";
  for (int f = 0; f < 6; ++f) {
    s += "f";
    for (int k = 0; k < 4; ++k) {
      const int v = kQuads[f][k];
      s.append(" ").append(std::to_string(negative ? v - 8 : v + 1));
      if (normals) s.append("/").append(std::to_string(k + 1)).append("/").append(std::to_string(negative ? f - 6 : f + 1));
    }
    s += "\n";
  }
  return s + "l 1 2\n";
}

std::string off(const char* magic, bool colors) {
  std::string s = std::string(magic) + "\n# seed cube\n8 6 12\n";
  const bool normals = std::strchr(magic, 'N') != nullptr;
  for (const auto& v : kCube) {
    s += num(v[0]) + " " + num(v[1]) + " " + num(v[2]);
    if (normals) s += " 0 0 1";
    if (colors) s += " 0.5 0.5 0.5 1";
    s += "\n";
  }
  for (const auto& q : kQuads) s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " + std::to_string(q[3]) + (colors ? " 255 0 0\n" : "\n");
  return s;
}

std::string offBinary() {
  std::string s = "OFF BINARY\n";
  put<int32_t>(s, 8, true), put<int32_t>(s, 6, true), put<int32_t>(s, 0, true);
  for (const auto& v : kCube)
    for (float c : v) put<float>(s, c, true);
  for (const auto& q : kQuads) {
    put<int32_t>(s, 4, true);
    for (int v : q) put<int32_t>(s, v, true);
    put<int32_t>(s, 0, true);
  }
  return s;
}

std::string stl(bool binary) {
  std::string a = "solid cube\n", b(80, ' ');
  put<uint32_t>(b, 12);
  for (const auto& q : kQuads)
    for (int t = 0; t < 2; ++t) {
      const int c[3] = {q[0], q[1 + t], q[2 + t]};
      a += "  facet normal 0 0 0\n    outer loop\n";
      for (int k = 0; k < 3; ++k) put<float>(b, 0.0f);
      for (int k : c) {
        a += "      vertex " + num(kCube[k][0]) + " " + num(kCube[k][1]) + " " + num(kCube[k][2]) + "\n";
        for (float x : kCube[k]) put<float>(b, x);
      }
      a += "    endloop\n  endfacet\n";
      put<uint16_t>(b, 0);
    }
  a += "endsolid cube\n";
  return binary ? b : a;
}

std::string base64(const std::string& in) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(table[(v >> (6 * k)) & 63]);
  }
  if (i + 1 == in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    out += {table[v >> 18], table[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], '='};
  }
  return out;
}

// A cube as one indexed primitive (16-bit indices) under a translated node.
std::pair<std::string, std::string> gltfCube() {
  std::string bin;
  for (const auto& v : kCube)
    for (float c : v) put<float>(bin, c);
  for (const auto& q : kQuads)
    for (int k : {0, 1, 2, 0, 2, 3}) put<uint16_t>(bin, uint16_t(q[k]));
  const std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
      "\"nodes\":[{\"translation\":[1,0,0],\"mesh\":0,\"children\":[1]},{\"scale\":[2,2,2]}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":4}]}],"
      "\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) + "URI}],"
      "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":96},{\"buffer\":0,\"byteOffset\":96,\"byteLength\":72}],"
      "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":8,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,1]},"
      "{\"bufferView\":1,\"componentType\":5123,\"count\":36,\"type\":\"SCALAR\"}]}";
  return {json, bin};
}

std::string glb(std::string json, const std::string& bin) {
  const size_t at = json.find("URI");
  json.replace(at, 3, "");
  while (json.size() % 4) json.push_back(' ');
  std::string out;
  put<uint32_t>(out, 0x46546C67u);
  put<uint32_t>(out, 2);
  put<uint32_t>(out, uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  put<uint32_t>(out, uint32_t(json.size()));
  put<uint32_t>(out, 0x4E4F534Au);
  out += json;
  put<uint32_t>(out, uint32_t(bin.size()));
  put<uint32_t>(out, 0x004E4942u);
  return out + bin;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string tempName(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ar_seed_" + std::to_string(::getpid()) + "_" + name)).string();
}

Image gradient(uint32_t w, uint32_t h, uint32_t c) {
  Image img = Image::filled(w, h, c);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      for (uint32_t k = 0; k < c; ++k) img.at(x, y, k) = float((x + y * 3 + k * 5) % 17) / 16.0f;
  return img;
}

std::string exrUncompressed(uint32_t w, uint32_t h) {
  const std::string path = tempName("u.exr");
  Imf::Header header(static_cast<int>(w), static_cast<int>(h));
  header.compression() = Imf::NO_COMPRESSION;
  header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
  std::vector<float> data(size_t(w) * h);
  for (size_t i = 0; i < data.size(); ++i) data[i] = float(i % 7) / 6.0f;
  header.channels().insert("A", Imf::Channel(Imf::FLOAT));
  {
    Imf::OutputFile file(path.c_str(), header);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(data.data()), sizeof(float), sizeof(float) * w));
    fb.insert("A", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(data.data()), sizeof(float), sizeof(float) * w));
    file.setFrameBuffer(fb);
    file.writePixels(int(h));
  }
  std::string bytes = slurp(path);
  std::filesystem::remove(path);
  return bytes;
}

} // namespace

std::vector<std::pair<std::string, std::string>> meshSeeds(const std::string& ext) {
  if (ext == "obj") return {{"cube.obj", objCube(false, false)}, {"cube_vn.obj", objCube(true, false)}, {"cube_neg.obj", objCube(true, true)}};
  if (ext == "ply")
    return {{"cube_ascii.ply", ply("ascii", true, false, "uchar", "int", false)},
            {"cube_extra.ply", ply("ascii", false, false, "uint", "uint", true)},
            {"cube_le.ply", ply("binary_little_endian", true, false, "uchar", "int", false)},
            {"cube_be_extra.ply", ply("binary_big_endian", false, false, "int", "uint", true)},
            {"strips_ascii.ply", ply("ascii", false, true, "int", "int", false)},
            {"strips_le.ply", ply("binary_little_endian", false, true, "uint", "int", true)}};
  if (ext == "off") return {{"cube.off", off("OFF", false)}, {"cube_c.off", off("COFF", true)}, {"cube_n.off", off("NOFF", false)}, {"cube_b.off", offBinary()}};
  if (ext == "stl") return {{"cube_ascii.stl", stl(false)}, {"cube_bin.stl", stl(true)}};
  if (ext == "gltf") {
    auto [json, bin] = gltfCube();
    std::string j = json;
    j.replace(j.find("URI"), 3, ",\"uri\":\"data:application/octet-stream;base64," + base64(bin) + "\"");
    return {{"cube.gltf", j}};
  }
  if (ext == "glb") {
    auto [json, bin] = gltfCube();
    return {{"cube.glb", glb(json, bin)}};
  }
  return {};
}

std::vector<std::pair<std::string, std::string>> imageSeeds(const std::string& ext) {
  std::vector<std::pair<std::string, std::string>> out;
  if (ext == "png") {
    const struct { const char* name; uint32_t w, h, c; bool sixteen; } shapes[] = {
        {"gray8.png", 16, 16, 1, false}, {"rgb16.png", 8, 12, 3, true}, {"graya8.png", 9, 7, 2, false}};
    for (const auto& s : shapes) {
      const std::string path = tempName(s.name);
      auto r = s.sixteen ? writePng16(path, gradient(s.w, s.h, s.c), false) : writePng8(path, gradient(s.w, s.h, s.c), false);
      if (r) out.emplace_back(s.name, slurp(path));
      std::filesystem::remove(path);
    }
  } else if (ext == "exr") {
    out.emplace_back("ya_none.exr", exrUncompressed(8, 8));
    ExrFrame frame;
    frame.width = 6;
    frame.height = 5;
    for (const char* name : {"R", "G", "B"}) {
      ExrChannel c{name, std::vector<float>(30)};
      for (size_t i = 0; i < c.data.size(); ++i) c.data[i] = float(i % 5) / 4.0f;
      frame.channels.push_back(c);
    }
    const std::string path = tempName("rgb.exr");
    if (writeExrFrame(path, frame)) out.emplace_back("rgb_zip.exr", slurp(path));
    std::filesystem::remove(path);
  }
  return out;
}

} // namespace ar::test
