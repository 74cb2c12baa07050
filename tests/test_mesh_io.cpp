// Mesh import (glTF 2.0 features, OBJ/PLY/OFF/STL), the shared data meshes, seams, and the
// curvature PLY exchange file (SPEC.md sections 1 and 11).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh_io.hpp"
#include "engine/mesh/multiscale_normals.hpp"
#include "engine/mesh/prepare.hpp"
#include "tests/support/mesh_shapes.hpp"

using namespace ar;
namespace fs = std::filesystem;

namespace {

std::string dataPath(const std::string& rel) { return std::string(AR_SHARED_DATA_DIR) + "/" + rel; }

// A fresh folder per test, removed at the end.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("ar_mesh_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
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

template <typename T>
void append(std::string& buf, const std::vector<T>& values) {
  buf.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  while (buf.size() % 4) buf.push_back('\0');
}

// A glTF exercising the importer: TRS and matrix nodes under a parent, a mirrored node,
// indexed triangles with 8-bit indices, a 16-bit strip, a 32-bit fan, a non-indexed list,
// a points primitive (to be skipped) and a perspective camera. Each primitive is a unit
// square at its own height z so that nothing welds across primitives.
struct TestGltf {
  std::string json, bin;
};
TestGltf makeTestGltf(bool withNormals, const std::string& bufferUri) {
  std::string bin;
  std::vector<std::string> views, accessors;
  auto addView = [&](size_t offset, size_t length) {
    views.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" + std::to_string(length) + "}");
    return views.size() - 1;
  };
  auto addAccessor = [&](size_t view, int componentType, size_t count, const char* type) {
    accessors.push_back("{\"bufferView\":" + std::to_string(view) + ",\"componentType\":" + std::to_string(componentType) +
                        ",\"count\":" + std::to_string(count) + ",\"type\":\"" + type + "\"}");
    return accessors.size() - 1;
  };
  auto addFloats = [&](const std::vector<float>& v) {
    size_t off = bin.size();
    append(bin, v);
    return addAccessor(addView(off, v.size() * 4), 5126, v.size() / 3, "VEC3");
  };
  auto square = [](float z) { return std::vector<float>{0, 0, z, 1, 0, z, 1, 1, z, 0, 1, z}; };
  size_t posA = addFloats(square(0)), posB = addFloats(square(1)), posC = addFloats(square(2));
  size_t posE = addFloats(square(4));
  size_t posD = addFloats({0, 0, 3, 1, 0, 3, 1, 1, 3, 0, 0, 3, 1, 1, 3, 0, 1, 3});
  size_t nrm4 = addFloats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  size_t nrm6 = addFloats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  size_t off = bin.size();
  append(bin, std::vector<uint8_t>{0, 1, 2, 0, 2, 3});
  size_t idx8 = addAccessor(addView(off, 6), 5121, 6, "SCALAR");
  off = bin.size();
  append(bin, std::vector<uint16_t>{0, 1, 3, 2});
  size_t idx16 = addAccessor(addView(off, 8), 5123, 4, "SCALAR");
  off = bin.size();
  append(bin, std::vector<uint32_t>{0, 1, 2, 3});
  size_t idx32 = addAccessor(addView(off, 16), 5125, 4, "SCALAR");

  auto prim = [&](size_t pos, size_t nrm, long idx, int mode) {
    std::string s = "{\"attributes\":{\"POSITION\":" + std::to_string(pos);
    if (withNormals) s += ",\"NORMAL\":" + std::to_string(nrm);
    s += "}";
    if (idx >= 0) s += ",\"indices\":" + std::to_string(idx);
    return s + ",\"mode\":" + std::to_string(mode) + "}";
  };
  std::string meshes = "[{\"primitives\":[" + prim(posA, nrm4, long(idx8), 4) + "," + prim(posB, nrm4, long(idx16), 5) + "," +
                       prim(posC, nrm4, long(idx32), 6) + "," + prim(posD, nrm6, -1, 4) + "," + prim(posE, nrm4, -1, 0) +
                       "]},{\"primitives\":[" + prim(posA, nrm4, long(idx8), 4) + "]}]";
  char s45[32];
  std::snprintf(s45, sizeof s45, "%.17g", std::sqrt(0.5));
  std::string nodes =
      "[{\"translation\":[1,2,3],\"rotation\":[0,0," + std::string(s45) + "," + std::string(s45) +
      "],\"scale\":[2,2,2],\"children\":[1,2]},"
      "{\"mesh\":0},"
      "{\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 10,0,0,1],\"mesh\":1},"
      "{\"translation\":[0,0,5],\"camera\":0},"
      "{\"translation\":[-5,0,0],\"scale\":[-1,1,1],\"mesh\":1}]";
  std::string join;
  auto list = [](const std::vector<std::string>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
    return s + "]";
  };
  std::string uri = bufferUri.empty() ? "" : ",\"uri\":\"" + bufferUri + "\"";
  TestGltf g;
  g.bin = bin;
  g.json = "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,3,4]}],\"nodes\":" + nodes +
           ",\"meshes\":" + meshes +
           ",\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.8,\"znear\":0.1,\"zfar\":100,\"aspectRatio\":1.5}}]"
           ",\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) + uri + "}],\"bufferViews\":" + list(views) +
           ",\"accessors\":" + list(accessors) + "}";
  return g;
}

std::string glbContainer(const std::string& json, const std::string& bin) {
  std::string j = json;
  while (j.size() % 4) j.push_back(' ');
  std::string out;
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);  // "glTF"
  u32(2);
  u32(uint32_t(12 + 8 + j.size() + 8 + bin.size()));
  u32(uint32_t(j.size()));
  u32(0x4E4F534A);  // JSON
  out += j;
  u32(uint32_t(bin.size()));
  u32(0x004E4942);  // BIN
  out += bin;
  return out;
}

bool hasPosition(const Mesh& m, glm::vec3 p) {
  for (auto& q : m.positions)
    if (glm::length(q - p) < 1e-5f * (1.0f + glm::length(p))) return true;
  return false;
}

void expectTestGltf(const Mesh& m, bool withNormals) {
  // 8 triangles under node 1 (2 list + 2 strip + 2 fan + 2 non-indexed), 2 under the matrix
  // node, 2 under the mirrored node; the points primitive is skipped.
  EXPECT_EQ(m.triangleCount(), 12u);
  EXPECT_EQ(m.vertexCount(), 26u);
  EXPECT_EQ(m.report.skippedPrimitives, 1u);
  EXPECT_EQ(m.report.weldedVertices, 2u);  // the non-indexed square's repeated corners
  EXPECT_EQ(m.report.computedNormals, withNormals ? 0u : 1u);
  // T(1,2,3)·Rz(90°)·S(2) takes (1,0,0) to (1,4,3); the matrix child adds (10,0,0) first.
  EXPECT_TRUE(hasPosition(m, {1, 4, 3}));
  EXPECT_TRUE(hasPosition(m, {1, 22, 3}));
  EXPECT_TRUE(hasPosition(m, {-6, 1, 0}));  // mirrored node: (1,1,0) -> (-1,1,0) + (-5,0,0)
  // Every triangle (strips, fans, the mirrored node included) is counter-clockwise about its normal.
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    const uint32_t* t = &m.indices[3 * f];
    glm::vec3 g = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
    EXPECT_GT(glm::dot(g, m.normals[t[0]]), 0.0f) << "triangle " << f;
  }
  ASSERT_TRUE(m.camera.has_value());
  EXPECT_FLOAT_EQ(m.camera->yfov, 0.8f);
  EXPECT_FLOAT_EQ(m.camera->znear, 0.1f);
  EXPECT_FLOAT_EQ(m.camera->zfar, 100.0f);
  EXPECT_FLOAT_EQ(m.camera->aspect, 1.5f);
  glm::vec4 eye = m.camera->view * glm::vec4(0, 0, 5, 1), origin = m.camera->view * glm::vec4(0, 0, 0, 1);
  EXPECT_NEAR(glm::length(glm::vec3(eye)), 0.0f, 1e-5f);
  EXPECT_NEAR(origin.z, -5.0f, 1e-5f);  // in front of the camera, which looks down -Z
}

} // namespace

TEST(MeshIo, GltfEmbeddedBufferFeatures) {
  TempDir dir;
  TestGltf g = makeTestGltf(true, "");
  TestGltf embedded = makeTestGltf(true, "data:application/octet-stream;base64," + base64(g.bin));
  writeFile(dir.file("scene.gltf"), embedded.json);
  auto m = loadMesh(dir.file("scene.gltf"));
  ASSERT_TRUE(m) << m.error().describe();
  expectTestGltf(*m, true);
}

TEST(MeshIo, GltfExternalBufferAndGlb) {
  TempDir dir;
  TestGltf g = makeTestGltf(true, "scene.bin");
  writeFile(dir.file("scene.gltf"), g.json);
  writeFile(dir.file("scene.bin"), g.bin);
  auto a = loadMesh(dir.file("scene.gltf"));
  ASSERT_TRUE(a) << a.error().describe();
  expectTestGltf(*a, true);

  TestGltf inGlb = makeTestGltf(true, "");
  writeFile(dir.file("scene.glb"), glbContainer(inGlb.json, inGlb.bin));
  auto b = loadMesh(dir.file("scene.glb"));
  ASSERT_TRUE(b) << b.error().describe();
  expectTestGltf(*b, true);
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->indices, b->indices);
}

TEST(MeshIo, GltfWithoutNormalsComputesThem) {
  TempDir dir;
  TestGltf g = makeTestGltf(false, "");
  writeFile(dir.file("scene.glb"), glbContainer(g.json, g.bin));
  auto m = loadMesh(dir.file("scene.glb"));
  ASSERT_TRUE(m) << m.error().describe();
  expectTestGltf(*m, false);
}

TEST(MeshIo, OpenMeshFormats) {
  TempDir dir;
  // A unit cube: 8 vertices, 6 quads -> 12 triangles, closed.
  const char* v = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::string obj, off = "OFF\n8 6 0\n", ply = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (const char* p = v; *p;) {
    const char* e = std::strchr(p, '\n');
    obj += "v " + std::string(p, e) + "\n";
    off += std::string(p, e) + "\n";
    ply += std::string(p, e) + "\n";
    p = e + 1;
  }
  for (auto& q : quads) {
    obj += "f " + std::to_string(q[0] + 1) + " " + std::to_string(q[1] + 1) + " " + std::to_string(q[2] + 1) + " " + std::to_string(q[3] + 1) + "\n";
    std::string face = "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
    off += face;
    ply += face;
  }
  // Binary little-endian PLY of the same cube.
  std::string bply = "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  const float cv[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  bply.append(reinterpret_cast<const char*>(cv), sizeof(cv));
  for (auto& q : quads) {
    bply.push_back(char(4));
    for (int k = 0; k < 4; ++k) bply.append(reinterpret_cast<const char*>(&q[k]), 4);
  }
  // ASCII and binary STL: triangles with repeated corners, welded by the reader or by us.
  std::string stl = "solid cube\n";
  std::string bstl(80, '\0');
  uint32_t ntri = 12;
  bstl.append(reinterpret_cast<const char*>(&ntri), 4);
  for (auto& q : quads)
    for (int t = 0; t < 2; ++t) {
      int c[3] = {q[0], q[1 + t], q[2 + t]};
      stl += "facet normal 0 0 0\nouter loop\n";
      float zero[3] = {0, 0, 0};
      bstl.append(reinterpret_cast<const char*>(zero), 12);
      for (int k : c) {
        stl += "vertex " + std::to_string(cv[k][0]) + " " + std::to_string(cv[k][1]) + " " + std::to_string(cv[k][2]) + "\n";
        bstl.append(reinterpret_cast<const char*>(cv[k]), 12);
      }
      stl += "endloop\nendfacet\n";
      bstl.append(2, '\0');
    }
  stl += "endsolid cube\n";
  const std::pair<const char*, std::string> files[] = {{"cube.obj", obj}, {"cube.off", off}, {"cube.ply", ply},
                                                       {"cubeb.ply", bply}, {"cube.stl", stl}, {"cubeb.stl", bstl}};
  for (const auto& [name, content] : files) {
    writeFile(dir.file(name), content);
    auto m = loadMesh(dir.file(name));
    ASSERT_TRUE(m) << name << ": " << m.error().describe();
    EXPECT_EQ(m->triangleCount(), 12u) << name;
    EXPECT_EQ(m->report.boundaryEdges, 0u) << name << " should be closed";
    EXPECT_NEAR(glm::length(m->boundsMax - m->boundsMin), std::sqrt(3.0f), 1e-6f) << name;
    auto c = computeCurvatures(*m);
    ASSERT_TRUE(c) << name << ": " << c.error().describe();
    auto ok = validateMesh(*m);
    EXPECT_TRUE(ok) << name << ": " << ok.error().describe();
  }
}

TEST(MeshIo, ObjNormalsAreUsed) {
  TempDir dir;
  writeFile(dir.file("n.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 0 2\nvn 0 0 2\nf 1//1 2//2 3//3\n");
  auto m = loadMesh(dir.file("n.obj"));
  ASSERT_TRUE(m) << m.error().describe();
  EXPECT_EQ(m->report.computedNormals, 0u);
  EXPECT_NEAR(m->normals[0].z, 1.0f, 1e-6f);  // renormalized
}

TEST(MeshIo, BadFilesGiveDocumentedErrors) {
  TempDir dir;
  struct Case { const char* name; std::string content; ErrorCode code; };
  const std::string plyHead = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string bplyHead = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  TestGltf g = makeTestGltf(true, "");
  std::string glb = glbContainer(g.json, g.bin);
  std::string stlBin(80, '\0');
  uint32_t five = 5;
  stlBin.append(reinterpret_cast<const char*>(&five), 4);
  stlBin.append(60, '\0');
  const Case cases[] = {
      {"garbage.obj", "this is not\nan obj file\n", ErrorCode::ParseError},
      {"empty.obj", "", ErrorCode::InvalidMesh},
      {"comments.obj", "# nothing\n\n", ErrorCode::InvalidMesh},
      {"points.obj", "v 0 0 0\nv 1 0 0\n", ErrorCode::InvalidMesh},
      {"degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", ErrorCode::InvalidMesh},
      {"header.ply", plyHead.substr(0, 40), ErrorCode::ParseError},
      {"truncated.ply", plyHead + "0 0 0\n1 0 0\n0 1", ErrorCode::ParseError},
      {"truncatedb.ply", bplyHead + std::string(20, '\0'), ErrorCode::ParseError},
      {"truncated.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n", ErrorCode::ParseError},
      {"garbage.off", "OFF\nxx yy\n", ErrorCode::ParseError},
      {"truncated.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0", ErrorCode::ParseError},
      {"truncatedb.stl", stlBin, ErrorCode::ParseError},
      {"garbage.stl", "garbage", ErrorCode::ParseError},
      {"truncated.gltf", g.json.substr(0, g.json.size() / 2), ErrorCode::ParseError},
      {"truncated.glb", glb.substr(0, glb.size() - 40), ErrorCode::ParseError},
      {"short.glb", "glTF", ErrorCode::ParseError},
      {"mesh.xyz", "1 2 3", ErrorCode::InvalidArgument},
  };
  for (const auto& c : cases) {
    writeFile(dir.file(c.name), c.content);
    auto m = loadMesh(dir.file(c.name));
    ASSERT_FALSE(m) << c.name << " should fail";
    EXPECT_EQ(m.error().code, c.code) << c.name << ": " << m.error().describe();
    EXPECT_NE(m.error().message.find(c.name), std::string::npos) << "the message should name the file: " << m.error().message;
  }
  auto missing = loadMesh(dir.file("does-not-exist.obj"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::FileNotFound);
}

TEST(MeshIo, EveryDataMeshPrepares) {
  struct Case { const char* file; size_t vertices, faces; };
  // Vertex and face counts from shared/data/README.md (OBJ); glTF counts are what
  // Blender wrote (split vertices), checked only for being non-zero.
  const Case cases[] = {{"meshes/stanford-bunny.obj", 35947, 69451}, {"meshes/cow.obj", 2903, 5804},
                        {"meshes/fandisk.obj", 6475, 12946},         {"meshes/spot.obj", 2930, 5856},
                        {"meshes/teapot.obj", 3644, 6320},           {"gltf/suzanne.gltf", 0, 0},
                        {"gltf/bulge_morph.glb", 0, 0},              {"gltf/bending_tube_skin.glb", 0, 0}};
  for (const auto& c : cases) {
    std::string path = dataPath(c.file);
    ASSERT_TRUE(fs::exists(path)) << "test data missing: " << path;
    PrepareOptions options;
    options.multiScaleLevels = 4;
    auto m = prepareMesh(path, options);
    ASSERT_TRUE(m) << path << ": " << m.error().describe();
    if (c.vertices) {
      EXPECT_EQ(m->vertexCount(), c.vertices) << c.file;
      // Repairs may drop a few degenerate/duplicate faces, never more than 1%.
      EXPECT_LE(m->triangleCount(), c.faces) << c.file;
      EXPECT_GE(m->triangleCount(), c.faces * 99 / 100) << c.file;
    }
    EXPECT_GT(m->vertexCount(), 1000u) << c.file;
    auto valid = validateMesh(*m);
    ASSERT_TRUE(valid) << c.file << ": " << valid.error().describe();
    EXPECT_EQ(m->normalLevels.size(), 5u);
    // Sensible ranges, in units of the bounding-box diagonal D: the median edge is between
    // D/10000 and D/10 and the typical |k| (auto alpha) between 1/D and 10000/D, for meshes
    // of a few thousand to a few tens of thousands of vertices.
    const float diag = glm::length(m->boundsMax - m->boundsMin);
    EXPECT_GT(m->featureSize, diag * 1e-4f) << c.file;
    EXPECT_LT(m->featureSize, diag * 0.1f) << c.file;
    EXPECT_GT(m->autoAlpha * diag, 1.0f) << c.file;
    EXPECT_LT(m->autoAlpha * diag, 1e4f) << c.file;
    std::printf("[ measure  ] %-28s v %zu f %zu welded %u boundary %u alpha*D %.2f feature/D %.5f\n", c.file,
                m->vertexCount(), m->triangleCount(), m->report.weldedVertices, m->report.boundaryEdges,
                m->autoAlpha * diag, m->featureSize / diag);
  }
}

TEST(MeshIo, SeamVerticesGetIdenticalValues) {
  for (const char* file : {"gltf/suzanne.gltf", "gltf/bending_tube_skin.glb"}) {
    std::string path = dataPath(file);
    ASSERT_TRUE(fs::exists(path)) << "test data missing: " << path;
    PrepareOptions options;
    options.multiScaleLevels = 2;
    auto m = prepareMesh(path, options);
    ASSERT_TRUE(m) << path << ": " << m.error().describe();
    EXPECT_GT(m->report.weldedVertices, 0u) << file << " is expected to have split (seam) vertices";
    // Group vertices by exact position: every copy must carry bit-identical results.
    std::map<std::tuple<float, float, float>, uint32_t> first;
    size_t shared = 0;
    for (uint32_t v = 0; v < m->vertexCount(); ++v) {
      auto key = std::make_tuple(m->positions[v].x, m->positions[v].y, m->positions[v].z);
      auto [it, inserted] = first.emplace(key, v);
      if (inserted) continue;
      ++shared;
      uint32_t u = it->second;
      ASSERT_EQ(m->k1[u], m->k1[v]) << file << " vertices " << u << " and " << v;
      ASSERT_EQ(m->k2[u], m->k2[v]) << file;
      ASSERT_EQ(m->d1[u], m->d1[v]) << file;
      ASSERT_EQ(m->d2[u], m->d2[v]) << file;
      for (size_t l = 1; l < m->normalLevels.size(); ++l) ASSERT_EQ(m->normalLevels[l][u], m->normalLevels[l][v]) << file;
    }
    EXPECT_GT(shared, 0u) << file;
  }
}

TEST(MeshIo, CurvaturePlyRoundTrip) {
  TempDir dir;
  Mesh m = test::torus(1.0, 0.4, 24, 12);
  ASSERT_TRUE(computeCurvatures(m));
  for (bool directions : {false, true}) {
    std::string path = dir.file(directions ? "d.ply" : "k.ply");
    auto w = saveCurvaturePly(m, path, directions);
    ASSERT_TRUE(w) << w.error().describe();
    test::PlyFile ply;
    std::string err;
    ASSERT_TRUE(test::readCurvaturePly(path, ply, err)) << err;
    std::vector<std::string> expected = {"x", "y", "z", "nx", "ny", "nz", "k1", "k2"};
    if (directions) expected.insert(expected.end(), {"d1x", "d1y", "d1z", "d2x", "d2y", "d2z"});
    EXPECT_EQ(ply.vertexProperties, expected);
    ASSERT_EQ(ply.vertices.size(), m.vertexCount());
    EXPECT_EQ(ply.indices, m.indices);
    for (size_t v = 0; v < m.vertexCount(); ++v) {
      const auto& r = ply.vertices[v];
      ASSERT_EQ(r[0], m.positions[v].x);
      ASSERT_EQ(r[5], m.normals[v].z);
      ASSERT_EQ(r[6], m.k1[v]);
      ASSERT_EQ(r[7], m.k2[v]);
      if (directions) {
        ASSERT_EQ(r[8], m.d1[v].x);
        ASSERT_EQ(r[13], m.d2[v].z);
      }
    }
  }
  // No temporary file is left behind, and a mesh without curvatures is refused with no file.
  size_t files = 0;
  for (auto& e : fs::directory_iterator(dir.path)) files += e.is_regular_file();
  EXPECT_EQ(files, 2u);
  Mesh bare = test::torus(1.0, 0.4, 8, 4);
  auto r = saveCurvaturePly(bare, dir.file("bare.ply"), false);
  EXPECT_FALSE(r);
  EXPECT_FALSE(fs::exists(dir.file("bare.ply")));
  auto io = saveCurvaturePly(m, dir.file("no/such/folder/x.ply"), false);
  ASSERT_FALSE(io);
  EXPECT_EQ(io.error().code, ErrorCode::IoError);
}

namespace ar {
// A vertex the reader cannot take (NaN coordinates) is named as such, not as an index error;
// a real out-of-range index keeps its own message.
TEST(MeshIo, UnreadableVerticesAreNamedInTheWarning) {
  TempDir dir;
  std::ofstream(dir.file("nan.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 1 1\nf 1 2 3\nf 1 3 4\n";
  auto m = loadMesh(dir.file("nan.obj"));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->triangleCount(), 1u);
  EXPECT_EQ(m->report.droppedInvalidFaces, 1u);
  ASSERT_FALSE(m->report.warnings.empty());
  EXPECT_NE(m->report.warnings[0].find("1 of the file's 4 vertices has non-finite (NaN/Inf) positions; 1 face using them dropped"),
            std::string::npos)
      << m->report.warnings[0];
  std::ofstream(dir.file("oor.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 5\n";
  auto o = loadMesh(dir.file("oor.obj"));
  ASSERT_TRUE(o.ok()) << o.error().describe();
  ASSERT_FALSE(o->report.warnings.empty());
  EXPECT_NE(o->report.warnings[0].find("out-of-range indices"), std::string::npos) << o->report.warnings[0];
}
} // namespace ar

namespace {

std::string plyBinary(const std::string& header, const std::vector<std::pair<char, double>>& values, bool big) {
  std::string s = header;
  for (auto [type, v] : values) {
    char b[8];
    size_t n = 0;
    switch (type) {
      case 'b': { uint8_t x = uint8_t(v); std::memcpy(b, &x, n = 1); break; }
      case 'i': { int32_t x = int32_t(v); std::memcpy(b, &x, n = 4); break; }
      case 'u': { uint32_t x = uint32_t(v); std::memcpy(b, &x, n = 4); break; }
      case 's': { uint16_t x = uint16_t(v); std::memcpy(b, &x, n = 2); break; }
      case 'f': { float x = float(v); std::memcpy(b, &x, n = 4); break; }
      default: { std::memcpy(b, &v, n = 8); break; }
    }
    if (big) std::reverse(b, b + n);
    s.append(b, n);
  }
  return s;
}

} // namespace

// Stanford-style tristrips (with -1 restarts), list counts of every integer type, extra
// elements and properties, in ASCII and both binary byte orders.
TEST(MeshIo, PlyTristripsListTypesAndExtraElements) {
  TempDir dir;
  // A unit square strip 0 1 2 3 (two triangles), a restart, and a second square 4 5 6 7.
  const std::string head =
      "ply\nformat FORMAT 1.0\ncomment scan\nobj_info scanner 1\nelement camera 1\nproperty float view_px\nproperty list uchar int tags\n"
      "element vertex 8\nproperty double x\nproperty float y\nproperty short z\nproperty uchar confidence\nproperty float intensity\n"
      "element tristrips 1\nproperty list COUNT int vertex_indices\nelement range_grid 2\nproperty list uchar int vertex_indices\nend_header\n";
  const double v[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 2}, {1, 0, 2}, {0, 1, 2}, {1, 1, 2}};
  const int strip[] = {0, 1, 2, 3, -1, 4, 5, 6, 7};
  auto build = [&](const std::string& format, const std::string& count, char countType, bool big) {
    std::string h = head;
    h.replace(h.find("FORMAT"), 6, format);
    h.replace(h.find("COUNT"), 5, count);
    if (format == "ascii") {
      h += "0.5 2 7 9\n";
      for (auto& p : v) h += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(int(p[2])) + " 255 0.25\n";
      h += "9";
      for (int i : strip) h.append(" ").append(std::to_string(i));
      return h + "\n1 0\n0\n";
    }
    std::vector<std::pair<char, double>> vals = {{'f', 0.5}, {'b', 2}, {'i', 7}, {'i', 9}};
    for (auto& p : v) vals.insert(vals.end(), {{'d', p[0]}, {'f', p[1]}, {'s', p[2]}, {'b', 255}, {'f', 0.25}});
    vals.push_back({countType, 9});
    for (int i : strip) vals.push_back({'i', i});
    vals.insert(vals.end(), {{'b', 1}, {'i', 0}, {'b', 0}});
    return plyBinary(h, vals, big);
  };
  const std::tuple<const char*, std::string> cases[] = {
      {"ascii.ply", build("ascii", "int", 'i', false)},
      {"le_uchar.ply", build("binary_little_endian", "uchar", 'b', false)},
      {"le_uint.ply", build("binary_little_endian", "uint", 'u', false)},
      {"be_int.ply", build("binary_big_endian", "int", 'i', true)},
      {"be_uint8.ply", build("binary_big_endian", "uint8", 'b', true)}};
  for (const auto& [name, bytes] : cases) {
    writeFile(dir.file(name), bytes);
    auto m = loadMesh(dir.file(name));
    ASSERT_TRUE(m) << name << ": " << m.error().describe();
    EXPECT_EQ(m->vertexCount(), 8u) << name;
    ASSERT_EQ(m->triangleCount(), 4u) << name;
    EXPECT_EQ(m->positions[7], glm::vec3(1, 1, 2)) << name;
    // Alternating winding: every triangle of both squares faces the same way (+z).
    for (size_t f = 0; f < 4; ++f) {
      const uint32_t* t = &m->indices[3 * f];
      const glm::vec3 n = glm::cross(m->positions[t[1]] - m->positions[t[0]], m->positions[t[2]] - m->positions[t[0]]);
      EXPECT_GT(n.z, 0.0f) << name << " triangle " << f;
    }
    EXPECT_TRUE(m->report.warnings.empty() || m->report.droppedInvalidFaces == 0) << name;
  }
}

// The hostile inputs of the issue: each is refused with a ParseError that says what is
// wrong, at once (no hang, no huge allocation, no crash).
TEST(MeshIo, HostileHeadersAreRefusedClearly) {
  TempDir dir;
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::tuple<const char*, std::string, const char*> cases[] = {
      {"nocount.ply", "ply\nformat ascii 1.0\nelement vertex\n" + xyz + "end_header\n0 0 0\n", "has no valid count"},
      {"control.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "\x01end_header\n0 0 0\n", "control character"},
      {"early.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n0\n", "property before any element"},
      {"huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" + xyz + "end_header\n" + std::string(24, '\0'),
       "more than the file's"},
      {"slash.obj", "f /3\n", "no recognizable geometry"},
      {"huge.off", "OFF\n4000000000 1 0\n0 0 0\n", "more than the file can hold"},
  };
  for (const auto& [name, bytes, what] : cases) {
    writeFile(dir.file(name), bytes);
    auto m = loadMesh(dir.file(name));
    ASSERT_FALSE(m) << name;
    EXPECT_EQ(m.error().code, ErrorCode::ParseError) << name << ": " << m.error().describe();
    EXPECT_NE(m.error().message.find(what), std::string::npos) << name << ": " << m.error().message;
    EXPECT_NE(m.error().message.find(name), std::string::npos) << name << ": " << m.error().message;
  }
  // Normals that do not exist are ignored, the face is kept.
  writeFile(dir.file("normals.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nf 1//3 2//2 3//9\n");
  auto n = loadMesh(dir.file("normals.obj"));
  ASSERT_TRUE(n) << n.error().describe();
  EXPECT_EQ(n->triangleCount(), 1u);
  // A GLB whose BIN chunk claims 4 bytes more than the file holds.
  TestGltf g = makeTestGltf(true, "");
  std::string glb = glbContainer(g.json, g.bin);
  uint32_t binLength = 0;
  const size_t binHeader = glb.size() - g.bin.size() - 8;
  std::memcpy(&binLength, glb.data() + binHeader, 4);
  binLength += 4;
  std::memcpy(glb.data() + binHeader, &binLength, 4);
  writeFile(dir.file("short.glb"), glb);
  auto b = loadMesh(dir.file("short.glb"));
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, ErrorCode::ParseError);
  EXPECT_NE(b.error().message.find("chunk 1 declares"), std::string::npos) << b.error().message;
}

// NaN/Inf positions are reported the same way for every format: how many of the file's
// vertices are non-finite and how many faces went with them.
TEST(MeshIo, NonFinitePositionsReportedAlikeForEveryFormat) {
  TempDir dir;
  const std::string plyHead = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                              "element face 3\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\nnan 1 1\n1 inf 1\n";
  const std::string faces = "3 0 1 2\n3 0 2 3\n3 1 2 4\n";
  const std::pair<const char*, std::string> files[] = {
      {"nan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 1 1\nv 1 inf 1\nf 1 2 3\nf 1 3 4\nf 2 3 5\n"},
      {"nan.ply", plyHead + verts + faces},
      {"nan.off", "OFF\n5 3 0\n" + verts + faces},
      {"nan.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
                  "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex nan 1 1\nendloop\nendfacet\n"
                  "facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 inf 1\nendloop\nendfacet\nendsolid\n"},
  };
  for (const auto& [name, bytes] : files) {
    writeFile(dir.file(name), bytes);
    auto m = loadMesh(dir.file(name));
    ASSERT_TRUE(m) << name << ": " << m.error().describe();
    EXPECT_EQ(m->triangleCount(), 1u) << name;
    EXPECT_EQ(m->report.droppedInvalidFaces, 2u) << name;
    EXPECT_EQ(m->report.nonFiniteVertices, 2u) << name;
    ASSERT_FALSE(m->report.warnings.empty()) << name;
    EXPECT_NE(m->report.warnings[0].find("2 of the file's 5 vertices have non-finite (NaN/Inf) positions; 2 faces using them dropped"),
              std::string::npos)
        << name << ": " << m->report.warnings[0];
  }
}

// OFF variants (colours, normals, comments, counts on the magic line, binary) and an ASCII
// STL whose solid name holds keywords.
TEST(MeshIo, OffVariantsAndStlSolidName) {
  TempDir dir;
  const std::pair<const char*, std::string> files[] = {
      {"c.off", "COFF # coloured\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 255 255 255\n"},
      {"n.off", "NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"},
      {"s.stl", "solid vertex facet endsolid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid vertex\n"},
  };
  for (const auto& [name, bytes] : files) {
    writeFile(dir.file(name), bytes);
    auto m = loadMesh(dir.file(name));
    ASSERT_TRUE(m) << name << ": " << m.error().describe();
    EXPECT_EQ(m->vertexCount(), 3u) << name;
    EXPECT_EQ(m->triangleCount(), 1u) << name;
    EXPECT_TRUE(m->report.warnings.empty() || m->report.droppedInvalidFaces == 0) << name;
  }
  std::string b = "OFF BINARY\n";
  auto be = [&](uint32_t v) { for (int k = 3; k >= 0; --k) b.push_back(char((v >> (8 * k)) & 0xFF)); };
  be(3), be(1), be(0);
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float f : v) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    be(u);
  }
  be(3), be(0), be(1), be(2), be(0);
  writeFile(dir.file("b.off"), b);
  auto m = loadMesh(dir.file("b.off"));
  ASSERT_TRUE(m) << m.error().describe();
  EXPECT_EQ(m->triangleCount(), 1u);
  EXPECT_EQ(m->positions[1], glm::vec3(1, 0, 0));
}
