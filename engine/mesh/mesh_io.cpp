#include "engine/mesh/mesh_io.hpp"

#include <tiny_gltf.h>

#include "engine/mesh/gltf_access.hpp"
#include "engine/mesh/mesh_parsers.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <string_view>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace ar {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

bool readWhole(const std::string& path, std::string& data) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  f.seekg(0, std::ios::end);
  std::streamoff size = f.tellg();
  if (size < 0) return false;
  data.resize(size_t(size));
  f.seekg(0);
  f.read(data.data(), size);
  return bool(f) || f.eof();
}

bool onlyCommentsOrBlank(std::string_view text) {
  size_t i = 0;
  while (i < text.size()) {
    size_t e = text.find('\n', i);
    if (e == std::string_view::npos) e = text.size();
    std::string_view line = text.substr(i, e - i);
    size_t k = line.find_first_not_of(" \t\r");
    if (k != std::string_view::npos && line[k] != '#') return false;
    i = e + 1;
  }
  return true;
}

bool finitePosition(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

std::string count(size_t n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

// Drops the triangles that use a vertex with a NaN/Inf coordinate and says so, for every
// format alike: how many of the file's vertices are non-finite (and how many of those could
// not be parsed at all) and how many faces went with them. The vertices stay (indices keep
// their meaning); repairMesh moves them out of the way.
// @return the number of non-finite vertices.
size_t dropNonFiniteFaces(Mesh& mesh, uint32_t malformed) {
  const size_t n = mesh.positions.size();
  std::vector<uint8_t> bad(n, 0);
  size_t nonFinite = 0;
  for (size_t v = 0; v < n; ++v)
    if (!finitePosition(mesh.positions[v])) bad[v] = 1, ++nonFinite;
  if (!nonFinite) return 0;
  std::vector<uint32_t> kept;
  kept.reserve(mesh.indices.size());
  size_t dropped = 0;
  for (size_t f = 0; f + 2 < mesh.indices.size(); f += 3) {
    const uint32_t* t = &mesh.indices[f];
    if ((t[0] < n && bad[t[0]]) || (t[1] < n && bad[t[1]]) || (t[2] < n && bad[t[2]])) {
      ++dropped;
      continue;
    }
    kept.insert(kept.end(), t, t + 3);
  }
  mesh.indices = std::move(kept);
  mesh.report.droppedInvalidFaces += uint32_t(dropped);
  std::string line = std::to_string(nonFinite) + " of the file's " + count(n, "vertex", "vertices") +
                     (nonFinite == 1 ? " has" : " have") + " non-finite (NaN/Inf) positions";
  if (malformed) line += " (" + std::to_string(malformed) + " of them unparsable coordinates)";
  line += "; " + count(dropped, "face", "faces") + " using them dropped";
  addWarning(mesh.report, line);
  return nonFinite;
}

// ---------------------------------------------------------------------------------------
// Polygon formats (OBJ, PLY, OFF, STL), through the hardened readers of mesh_parsers.hpp

Result<Mesh> loadPolygonFile(const std::string& path, const std::string& ext, const LoadOptions& options) {
  std::string data;
  if (!readWhole(path, data)) return makeError(ErrorCode::FileNotFound, "cannot read '" + path + "'");
  if (onlyCommentsOrBlank(data)) return makeError(ErrorCode::InvalidMesh, "'" + path + "' is empty");
  Result<meshparse::PolygonSoup> parsed = makeError(ErrorCode::Internal, "unreached");
  if (ext == ".obj") parsed = meshparse::parseObj(data, path);
  else if (ext == ".ply") parsed = meshparse::parsePly(data, path);
  else if (ext == ".off") parsed = meshparse::parseOff(data, path);
  else parsed = meshparse::parseStl(data, path);
  if (!parsed) return parsed.error();
  meshparse::PolygonSoup& soup = *parsed;
  std::string().swap(data);

  Mesh mesh;
  mesh.name = fs::path(path).stem().string();
  const size_t n = soup.positions.size();
  mesh.positions = std::move(soup.positions);
  // STL carries facet normals only: vertex normals are always computed for it.
  if (options.useFileNormals && ext != ".stl" && soup.normals.size() == n) mesh.normals = std::move(soup.normals);
  uint32_t invalid = 0;
  mesh.indices.reserve(soup.corners.size());
  for (size_t f = 0; f < soup.faceCount(); ++f) {
    const uint32_t* c = soup.corners.data() + soup.faceStart[f];
    const size_t k = soup.faceStart[f + 1] - soup.faceStart[f];
    bool good = k >= 3;
    for (size_t i = 0; i < k && good; ++i) good = c[i] < n;
    if (!good) {
      ++invalid;
      continue;
    }
    for (size_t i = 1; i + 1 < k; ++i) mesh.indices.insert(mesh.indices.end(), {c[0], c[i], c[i + 1]});
  }
  if (invalid) {
    mesh.report.droppedInvalidFaces += invalid;
    addWarning(mesh.report, count(invalid, "face", "faces") + " with out-of-range indices or fewer than 3 corners dropped");
  }
  if (mesh.positions.empty() && mesh.indices.empty())
    return makeError(ErrorCode::ParseError, "'" + path + "' holds no recognizable geometry (malformed file)");
  const size_t nonFinite = dropNonFiniteFaces(mesh, soup.malformedVertices);
  if (mesh.indices.empty()) {
    if (nonFinite)
      return makeError(ErrorCode::InvalidMesh, "'" + path + "' holds no readable faces: " + std::to_string(nonFinite) +
                                                   " of its " + count(n, "vertex", "vertices") +
                                                   (nonFinite == 1 ? " has" : " have") +
                                                   " non-finite (NaN/Inf) or unparsable coordinates");
    return makeError(ErrorCode::InvalidMesh, "'" + path + "' holds no faces");
  }
  return mesh;
}

// ---------------------------------------------------------------------------------------
// glTF 2.0

struct GltfBuilder {
  const tinygltf::Model& model;
  Mesh mesh;
  bool allNormals = true;
  Error error;
  bool failed = false;
  size_t visits = 0;  // node instances walked: a DAG that reuses nodes must not explode

  // Instancing budget: a small file must not make the importer balloon by reusing one
  // large accessor through many nodes.
  static constexpr size_t kMaxVisits = size_t(1) << 18;
  static constexpr size_t kMaxPrimitives = size_t(1) << 16;
  static constexpr size_t kMaxVertices = size_t(1) << 26;
  size_t primitives = 0;

  Result<void> addPrimitive(const tinygltf::Primitive& prim, const glm::mat4& world) {
    int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++mesh.report.skippedPrimitives;
      addWarning(mesh.report, "glTF primitives that are not triangles (points, lines) skipped");
      return {};
    }
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) {
      ++mesh.report.skippedPrimitives;
      addWarning(mesh.report, "glTF primitives without POSITION skipped");
      return {};
    }
    if (++primitives > kMaxPrimitives)
      return makeError(ErrorCode::ParseError, "the scene instances more than " + std::to_string(kMaxPrimitives) + " primitives");
    auto positions = gltf::readVec3(model, pos->second, "POSITION");
    if (!positions) return positions.error();
    if (positions->size() > kMaxVertices - mesh.positions.size())
      return makeError(ErrorCode::ParseError, "the scene instances more than " + std::to_string(kMaxVertices) + " vertices");
    std::vector<glm::vec3> normals;
    auto nrm = prim.attributes.find("NORMAL");
    if (nrm != prim.attributes.end()) {
      auto n = gltf::readVec3(model, nrm->second, "NORMAL");
      if (!n) return n.error();
      if (n->size() != positions->size()) return makeError(ErrorCode::ParseError, "NORMAL and POSITION counts differ");
      normals = std::move(*n);
    } else {
      allNormals = false;
    }
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      auto r = gltf::readIndices(model, prim.indices);
      if (!r) return r.error();
      idx = std::move(*r);
    } else {
      idx.resize(positions->size());
      for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
    }
    const std::vector<uint32_t> tris = gltf::triangleList(mode, idx);
    const bool mirror = glm::determinant(glm::mat3(world)) < 0.0f;
    const glm::mat3 normalMatrix = glm::inverseTranspose(glm::mat3(world));
    const uint32_t base = uint32_t(mesh.positions.size());
    for (size_t i = 0; i < positions->size(); ++i) {
      mesh.positions.push_back(glm::vec3(world * glm::vec4((*positions)[i], 1.0f)));
      glm::vec3 n = normals.empty() ? glm::vec3(0.0f) : normalMatrix * normals[i];
      float len = glm::length(n);
      mesh.normals.push_back(len > 0.0f ? n / len : n);
    }
    // Out-of-range indices are kept as such (shifted past the end) for repairMesh to drop.
    const uint32_t count = uint32_t(positions->size());
    for (size_t f = 0; f + 2 < tris.size(); f += 3) {
      uint32_t a = tris[f], b = tris[f + 1], c = tris[f + 2];
      if (mirror) std::swap(b, c);
      for (uint32_t v : {a, b, c}) mesh.indices.push_back(v < count ? base + v : UINT32_MAX);
    }
    return {};
  }

  void walk(int nodeIndex, const glm::mat4& parent, int depth) {
    if (failed) return;
    if (++visits > kMaxVisits) {
      failed = true;
      error = makeError(ErrorCode::ParseError, "the glTF scene instances more than " + std::to_string(kMaxVisits) + " nodes");
      return;
    }
    if (nodeIndex < 0 || size_t(nodeIndex) >= model.nodes.size() || depth > 128) {
      failed = true;
      error = makeError(ErrorCode::ParseError, "invalid or cyclic glTF node hierarchy");
      return;
    }
    const tinygltf::Node& node = model.nodes[size_t(nodeIndex)];
    glm::mat4 world = parent * gltf::nodeMatrix(node);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model.meshes.size()) {
        failed = true;
        error = makeError(ErrorCode::ParseError, "glTF node refers to a missing mesh");
        return;
      }
      for (const auto& prim : model.meshes[size_t(node.mesh)].primitives) {
        auto r = addPrimitive(prim, world);
        if (!r) {
          failed = true;
          error = r.error();
          return;
        }
      }
    }
    if (node.camera >= 0 && size_t(node.camera) < model.cameras.size() && !mesh.camera) {
      const tinygltf::Camera& cam = model.cameras[size_t(node.camera)];
      if (cam.type == "perspective") {
        MeshCamera mc;
        mc.name = cam.name.empty() ? node.name : cam.name;
        mc.view = glm::inverse(world);
        mc.yfov = float(cam.perspective.yfov);
        mc.znear = float(cam.perspective.znear);
        mc.zfar = float(cam.perspective.zfar);
        mc.aspect = float(cam.perspective.aspectRatio);
        mesh.camera = mc;
      } else {
        addWarning(mesh.report, "orthographic glTF camera ignored");
      }
    }
    for (int child : node.children) walk(child, world, depth + 1);
  }
};

Result<Mesh> loadGltf(const std::string& path, const LoadOptions& options, bool binary) {
  tinygltf::Model model;
  AR_TRY(gltf::loadModel(path, binary, model));
  GltfBuilder b{model, {}};
  b.mesh.name = fs::path(path).stem().string();
  const std::vector<int> roots = gltf::sceneRoots(model);
  for (int r : roots) b.walk(r, glm::mat4(1.0f), 0);
  if (b.failed) return makeError(b.error.code, "'" + path + "': " + b.error.message);
  if (b.mesh.indices.empty())
    return makeError(ErrorCode::InvalidMesh, "'" + path + "' holds no triangles in its scene");
  dropNonFiniteFaces(b.mesh, 0);
  if (b.mesh.indices.empty())
    return makeError(ErrorCode::InvalidMesh, "'" + path + "' holds no triangles with finite positions");
  if (!b.allNormals || !options.useFileNormals) {
    if (!b.allNormals) addWarning(b.mesh.report, "some glTF primitives lack normals: normals computed for the whole mesh");
    b.mesh.normals.clear();
  }
  return std::move(b.mesh);
}

void writeU32(std::string& out, uint32_t v) {
  char b[4];
  for (int i = 0; i < 4; ++i) b[i] = char((v >> (8 * i)) & 0xFF);
  out.append(b, 4);
}
void writeF32(std::string& out, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  writeU32(out, v);
}

} // namespace

Result<Mesh> loadMesh(const std::string& path, const LoadOptions& options) {
  try {
    std::error_code ec;
    if (!fs::exists(path, ec) || fs::is_directory(path, ec))
      return makeError(ErrorCode::FileNotFound, "mesh file '" + path + "' does not exist");
    {
      std::ifstream probe(path, std::ios::binary);
      if (!probe) return makeError(ErrorCode::FileNotFound, "cannot open mesh file '" + path + "'");
    }
    const std::string ext = lowerExtension(path);
    Result<Mesh> loaded = makeError(ErrorCode::Internal, "unreached");
    if (ext == ".gltf" || ext == ".glb") {
      loaded = loadGltf(path, options, ext == ".glb");
    } else if (ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl") {
      loaded = loadPolygonFile(path, ext, options);
      if (loaded && !options.useFileNormals) loaded->normals.clear();
    } else {
      return makeError(ErrorCode::InvalidArgument,
                       "'" + path + "': unknown mesh extension '" + ext + "' (expected .gltf .glb .obj .ply .off .stl)");
    }
    if (!loaded) return loaded.error();
    Mesh mesh = std::move(*loaded);
    auto repaired = repairMesh(mesh, options.repair);
    if (!repaired)
      return makeError(repaired.error().code, "'" + path + "': " + repaired.error().message);
    return mesh;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while loading '" + path + "'");
  } catch (const std::exception& e) {
    return makeError(ErrorCode::ParseError, "cannot load '" + path + "': " + e.what());
  }
}

Result<void> saveCurvaturePly(const Mesh& mesh, const std::string& path, bool directions) {
  const size_t n = mesh.positions.size();
  if (mesh.k1.size() != n || mesh.k2.size() != n || mesh.normals.size() != n)
    return makeError(ErrorCode::InvalidArgument, "saveCurvaturePly: the mesh has no curvatures (run computeCurvatures)");
  if (directions && (mesh.d1.size() != n || mesh.d2.size() != n))
    return makeError(ErrorCode::InvalidArgument, "saveCurvaturePly: the mesh has no principal directions");
  if (mesh.indices.size() % 3 != 0)
    return makeError(ErrorCode::InvalidArgument, "saveCurvaturePly: index count is not a multiple of 3");
  if (n > size_t(INT32_MAX)) return makeError(ErrorCode::InvalidArgument, "saveCurvaturePly: too many vertices");
  try {
    std::string out;
    out += "ply\nformat binary_little_endian 1.0\ncomment apparent relief per-vertex curvatures (k1 >= k2, convex positive)\n";
    out += "element vertex " + std::to_string(n) + "\n";
    for (const char* p : {"x", "y", "z", "nx", "ny", "nz", "k1", "k2"}) out += std::string("property float ") + p + "\n";
    if (directions)
      for (const char* p : {"d1x", "d1y", "d1z", "d2x", "d2y", "d2z"}) out += std::string("property float ") + p + "\n";
    out += "element face " + std::to_string(mesh.indices.size() / 3) + "\n";
    out += "property list uchar int vertex_indices\nend_header\n";
    out.reserve(out.size() + n * (directions ? 56 : 32) + mesh.indices.size() / 3 * 13);
    for (size_t v = 0; v < n; ++v) {
      for (int k = 0; k < 3; ++k) writeF32(out, mesh.positions[v][k]);
      for (int k = 0; k < 3; ++k) writeF32(out, mesh.normals[v][k]);
      writeF32(out, mesh.k1[v]);
      writeF32(out, mesh.k2[v]);
      if (directions) {
        for (int k = 0; k < 3; ++k) writeF32(out, mesh.d1[v][k]);
        for (int k = 0; k < 3; ++k) writeF32(out, mesh.d2[v][k]);
      }
    }
    for (size_t f = 0; f < mesh.indices.size(); f += 3) {
      out.push_back(char(3));
      for (int k = 0; k < 3; ++k) {
        if (mesh.indices[f + size_t(k)] >= n)
          return makeError(ErrorCode::InvalidArgument, "saveCurvaturePly: index out of range");
        writeU32(out, mesh.indices[f + size_t(k)]);
      }
    }

    // Unique temporary name next to the target, then an atomic rename.
    fs::path target(path);
    std::random_device rd;
    fs::path tmp = target;
    tmp += ".tmp-" + std::to_string(rd()) + std::to_string(rd());
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      if (!f) return makeError(ErrorCode::IoError, "cannot create '" + tmp.string() + "'");
      f.write(out.data(), std::streamsize(out.size()));
      f.flush();
      if (!f) {
        f.close();
        std::error_code ec;
        fs::remove(tmp, ec);
        return makeError(ErrorCode::IoError, "writing '" + tmp.string() + "' failed");
      }
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) {
      std::error_code ec2;
      fs::remove(tmp, ec2);
      return makeError(ErrorCode::IoError, "cannot rename to '" + path + "': " + ec.message());
    }
    return {};
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while writing '" + path + "'");
  } catch (const std::exception& e) {
    return makeError(ErrorCode::IoError, "writing '" + path + "' failed: " + e.what());
  }
}

} // namespace ar
