#include "engine/mesh/gltf_access.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>

#include "engine/mesh/mesh_parsers.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace ar::gltf {

namespace {
bool skipImages(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;  // geometry only: textures are not decoded
}


int componentBytes(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

} // namespace

// Bounds-checked view of an accessor's elements.
Result<AccessorView> viewAccessor(const tinygltf::Model& model, int index, const char* what) {
  if (index < 0 || size_t(index) >= model.accessors.size())
    return makeError(ErrorCode::ParseError, std::string(what) + ": accessor index out of range");
  const tinygltf::Accessor& acc = model.accessors[size_t(index)];
  if (acc.sparse.isSparse)
    return makeError(ErrorCode::ParseError, std::string(what) + ": sparse accessors are not supported");
  if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size())
    return makeError(ErrorCode::ParseError, std::string(what) + ": accessor without a valid buffer view");
  const tinygltf::BufferView& bv = model.bufferViews[size_t(acc.bufferView)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
    return makeError(ErrorCode::ParseError, std::string(what) + ": buffer view without a valid buffer");
  const tinygltf::Buffer& buf = model.buffers[size_t(bv.buffer)];
  AccessorView v;
  v.componentType = acc.componentType;
  v.normalized = acc.normalized;
  v.components = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
  int cb = componentBytes(acc.componentType);
  if (v.components <= 0 || cb == 0)
    return makeError(ErrorCode::ParseError, std::string(what) + ": unknown accessor type");
  size_t elem = size_t(v.components) * size_t(cb);
  v.stride = bv.byteStride ? bv.byteStride : elem;
  v.count = acc.count;
  if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
    return makeError(ErrorCode::ParseError, std::string(what) + ": buffer view exceeds its buffer");
  if (v.stride < elem) return makeError(ErrorCode::ParseError, std::string(what) + ": byteStride smaller than an element");
  if (v.count > 0) {
    // (count - 1) * stride + elem <= byteLength - byteOffset, without overflow.
    if (acc.byteOffset > bv.byteLength || bv.byteLength - acc.byteOffset < elem ||
        v.count - 1 > (bv.byteLength - acc.byteOffset - elem) / v.stride)
      return makeError(ErrorCode::ParseError, std::string(what) + ": accessor exceeds its buffer view");
  }
  v.data = buf.data.data() + bv.byteOffset + acc.byteOffset;
  return v;
}

Result<std::vector<glm::vec3>> readVec3(const tinygltf::Model& model, int index, const char* what) {
  auto v = viewAccessor(model, index, what);
  if (!v) return v.error();
  if (v->components != 3 || v->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    return makeError(ErrorCode::ParseError, std::string(what) + " must be float VEC3");
  std::vector<glm::vec3> out(v->count);
  for (size_t i = 0; i < v->count; ++i) std::memcpy(&out[i], v->data + i * v->stride, sizeof(glm::vec3));
  return out;
}

Result<std::vector<uint32_t>> readIndices(const tinygltf::Model& model, int index) {
  auto v = viewAccessor(model, index, "indices");
  if (!v) return v.error();
  if (v->components != 1) return makeError(ErrorCode::ParseError, "indices must be SCALAR");
  std::vector<uint32_t> out(v->count);
  for (size_t i = 0; i < v->count; ++i) {
    const unsigned char* p = v->data + i * v->stride;
    switch (v->componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[i] = *p; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); out[i] = s; break; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&out[i], p, 4); break;
      default: return makeError(ErrorCode::ParseError, "indices must be unsigned 8, 16 or 32-bit integers");
    }
  }
  return out;
}

glm::mat4 nodeMatrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(4 * c + r)];  // column-major
    return glm::mat4(m);
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (node.translation.size() == 3)
    t = glm::translate(glm::dmat4(1.0), glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)  // glTF stores (x, y, z, w); glm's constructor takes (w, x, y, z)
    r = glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
  if (node.scale.size() == 3)
    s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  return glm::mat4(t * r * s);
}

Result<void> loadModel(const std::string& path, bool binary, tinygltf::Model& model) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skipImages, nullptr);
  std::string err, warn;
  bool ok = false;
  try {
    if (binary) {
      // The container is checked before tinygltf sees it (tinygltf 2.7 reads past its buffer
      // when a chunk is shorter than its header says), and handed over from memory.
      std::ifstream f(path, std::ios::binary);
      if (!f) return makeError(ErrorCode::FileNotFound, "cannot open '" + path + "'");
      std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      if (bytes.size() > 0xFFFFFFF0u) return makeError(ErrorCode::ParseError, "GLB '" + path + "' is larger than 4 GiB");
      AR_TRY(meshparse::checkGlb(bytes, path));
      const std::string baseDir = std::filesystem::path(path).parent_path().string();
      uint32_t length = 0;  // checked: within the file
      std::memcpy(&length, bytes.data() + 8, 4);
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()), length,
                                       baseDir);
    } else {
      ok = loader.LoadASCIIFromFile(&model, &err, &warn, path);
    }
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while reading '" + path + "'");
  } catch (const std::exception& e) {
    err = e.what();
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    return makeError(ErrorCode::ParseError, "cannot parse glTF '" + path + "': " + (err.empty() ? "unknown error" : err));
  }
  return {};
}

std::vector<int> sceneRoots(const tinygltf::Model& model) {
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    size_t scene = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size()
                       ? size_t(model.defaultScene) : 0;
    roots = model.scenes[scene].nodes;
  } else {
    std::vector<uint8_t> isChild(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = 1;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!isChild[i]) roots.push_back(int(i));
  }
  return roots;
}

Result<std::vector<float>> readFloats(const tinygltf::Model& model, int index, int components, const char* what) {
  auto v = viewAccessor(model, index, what);
  if (!v) return v.error();
  if (v->components != components)
    return makeError(ErrorCode::ParseError, std::string(what) + " has " + std::to_string(v->components) +
                                                " components, expected " + std::to_string(components));
  const bool isFloat = v->componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (!isFloat && !v->normalized)
    return makeError(ErrorCode::ParseError, std::string(what) + " must be float or a normalized integer type");
  std::vector<float> out(v->count * size_t(components));
  const int cb = componentBytes(v->componentType);
  for (size_t i = 0; i < v->count; ++i)
    for (int c = 0; c < components; ++c) {
      const unsigned char* p = v->data + i * v->stride + size_t(c * cb);
      float f = 0.0f;
      switch (v->componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&f, p, 4); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: f = float(*p) / 255.0f; break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: f = std::max(float(int8_t(*p)) / 127.0f, -1.0f); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); f = float(s) / 65535.0f; break; }
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, p, 2); f = std::max(float(s) / 32767.0f, -1.0f); break; }
        default: return makeError(ErrorCode::ParseError, std::string(what) + ": unsupported component type");
      }
      out[i * size_t(components) + size_t(c)] = f;
    }
  return out;
}

Result<std::vector<glm::uvec4>> readJoints(const tinygltf::Model& model, int index, const char* what) {
  auto v = viewAccessor(model, index, what);
  if (!v) return v.error();
  if (v->components != 4) return makeError(ErrorCode::ParseError, std::string(what) + " must be VEC4");
  std::vector<glm::uvec4> out(v->count);
  for (size_t i = 0; i < v->count; ++i)
    for (int c = 0; c < 4; ++c) {
      const unsigned char* p = v->data + i * v->stride;
      if (v->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
        out[i][c] = p[c];
      } else if (v->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        uint16_t s;
        std::memcpy(&s, p + 2 * c, 2);
        out[i][c] = s;
      } else {
        return makeError(ErrorCode::ParseError, std::string(what) + " must be unsigned 8 or 16-bit integers");
      }
    }
  return out;
}

std::vector<uint32_t> triangleList(int mode, const std::vector<uint32_t>& idx) {
  std::vector<uint32_t> tris;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    tris.assign(idx.begin(), idx.begin() + ptrdiff_t(idx.size() / 3 * 3));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      size_t odd = i % 2;
      tris.insert(tris.end(), {idx[i], idx[i + 1 + odd], idx[i + 2 - odd]});
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < idx.size(); ++i) tris.insert(tris.end(), {idx[i], idx[i + 1], idx[0]});
  }
  return tris;
}

} // namespace ar::gltf
