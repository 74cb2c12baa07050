#include "tests/support/mesh_shapes.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <map>
#include <random>

#include "engine/mesh/subdivide.hpp"

namespace ar::test {

namespace {

constexpr double kPi = 3.14159265358979323846;

void orientFromOrigin(Mesh& m);

using Eval = std::function<void(double u, double v, glm::dvec3& p, glm::dvec3& n)>;

// Parametric grid over [0,1]²: nu × nv cells; a wrapped direction shares its first and last
// vertex column. Jitter moves vertices off the grid except on open parameter boundaries.
Mesh paramGrid(int nu, int nv, bool wrapU, bool wrapV, const Eval& eval, const ShapeOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  const int cu = wrapU ? nu : nu + 1, cv = wrapV ? nv : nv + 1;
  Mesh m;
  for (int j = 0; j < cv; ++j)
    for (int i = 0; i < cu; ++i) {
      double u = double(i) / nu, v = double(j) / nv;
      bool inU = wrapU || (i > 0 && i < nu), inV = wrapV || (j > 0 && j < nv);
      double ju = uni(rng), jv = uni(rng);
      if (o.jitter > 0 && inU && inV) {
        u += o.jitter * ju / nu;
        v += o.jitter * jv / nv;
      }
      glm::dvec3 p, n;
      eval(u, v, p, n);
      m.positions.push_back(glm::vec3(p));
      m.normals.push_back(glm::vec3(glm::normalize(n)));
    }
  auto id = [&](int i, int j) { return uint32_t((j % cv) * cu + (i % cu)); };
  std::bernoulli_distribution coin(0.5);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      bool other = o.randomDiagonals && coin(rng);
      uint32_t t[2][3] = {{a, b, c}, {a, c, d}};
      if (other) {
        uint32_t s[2][3] = {{a, b, d}, {b, c, d}};
        std::copy(&s[0][0], &s[0][0] + 6, &t[0][0]);
      }
      for (auto& tri : t) {
        glm::dvec3 p0(m.positions[tri[0]]), p1(m.positions[tri[1]]), p2(m.positions[tri[2]]);
        glm::dvec3 nsum = glm::dvec3(m.normals[tri[0]]) + glm::dvec3(m.normals[tri[1]]) + glm::dvec3(m.normals[tri[2]]);
        if (glm::dot(glm::cross(p1 - p0, p2 - p0), nsum) < 0) std::swap(tri[1], tri[2]);
        m.indices.insert(m.indices.end(), tri, tri + 3);
      }
    }
  if (!o.analyticNormals) m.normals.clear();
  return m;
}

// Unit-sphere icosahedron subdivision (shared midpoints, re-projected).
Mesh unitIcosphere(int subdivisions, const ShapeOptions& o) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& q : p) q = glm::normalize(q);
  std::vector<uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                             11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                             3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(glm::normalize(p[a] + p[b]));
      return mid[key] = uint32_t(p.size() - 1);
    };
    std::vector<uint32_t> g;
    for (size_t i = 0; i < f.size(); i += 3) {
      uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f.swap(g);
  }
  if (o.jitter > 0) {
    // Tangential jitter, a fraction of the typical edge length, then back onto the sphere.
    std::mt19937 rng(o.seed);
    std::uniform_real_distribution<double> uni(-0.5, 0.5);
    double edge = 1.1 / std::pow(2.0, subdivisions);
    for (auto& q : p) {
      glm::dvec3 r(uni(rng), uni(rng), uni(rng));
      r -= glm::dot(r, q) * q;
      q = glm::normalize(q + o.jitter * edge * r);
    }
  }
  Mesh m;
  for (auto& q : p) {
    m.positions.push_back(glm::vec3(q));
    m.normals.push_back(glm::vec3(q));
  }
  m.indices = f;
  orientFromOrigin(m);
  return m;
}

// Makes every face counter-clockwise seen from outside a surface star-shaped about 0.
void orientFromOrigin(Mesh& m) {
  for (size_t f = 0; f < m.indices.size(); f += 3) {
    glm::dvec3 a(m.positions[m.indices[f]]), b(m.positions[m.indices[f + 1]]), c(m.positions[m.indices[f + 2]]);
    if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0) std::swap(m.indices[f + 1], m.indices[f + 2]);
  }
}

} // namespace

Mesh icosphere(double r, int subdivisions, const ShapeOptions& o) {
  Mesh m = unitIcosphere(subdivisions, o);
  for (auto& p : m.positions) p = glm::vec3(glm::dvec3(p) * r);
  if (!o.analyticNormals) m.normals.clear();
  m.name = "icosphere";
  return m;
}

Mesh uvSphere(double r, int rings, int segments, const ShapeOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  Mesh m;
  auto add = [&](double theta, double phi) {
    glm::dvec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    m.positions.push_back(glm::vec3(r * n));
    m.normals.push_back(glm::vec3(n));
  };
  add(0, 0);  // north pole: vertex 0
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      double theta = kPi * j / rings, phi = 2 * kPi * i / segments;
      double a = uni(rng), b = uni(rng);
      if (o.jitter > 0) {
        theta += o.jitter * a * kPi / rings;
        phi += o.jitter * b * 2 * kPi / segments;
      }
      add(theta, phi);
    }
  add(kPi, 0);  // south pole: last vertex
  const uint32_t south = uint32_t(m.positions.size() - 1);
  auto id = [&](int j, int i) { return uint32_t(1 + (j - 1) * segments + (i % segments)); };
  for (int i = 0; i < segments; ++i) {
    m.indices.insert(m.indices.end(), {0u, id(1, i), id(1, i + 1)});
    m.indices.insert(m.indices.end(), {south, id(rings - 1, i + 1), id(rings - 1, i)});
  }
  std::bernoulli_distribution coin(0.5);
  for (int j = 1; j + 1 < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      uint32_t a = id(j, i), b = id(j + 1, i), c = id(j + 1, i + 1), d = id(j, i + 1);
      if (o.randomDiagonals && coin(rng)) m.indices.insert(m.indices.end(), {a, b, d, b, c, d});
      else m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
  orientFromOrigin(m);
  if (!o.analyticNormals) m.normals.clear();
  m.name = "uvsphere";
  return m;
}

Mesh openCylinder(double r, double height, int segments, int rows, const ShapeOptions& o) {
  Mesh m = paramGrid(segments, rows, true, false, [&](double u, double v, glm::dvec3& p, glm::dvec3& n) {
    double phi = 2 * kPi * u;
    n = glm::dvec3(std::cos(phi), std::sin(phi), 0);
    p = glm::dvec3(r * n.x, r * n.y, height * v);
  }, ShapeOptions{o.jitter, o.randomDiagonals, true, o.seed, 0.0});
  if (!o.analyticNormals) m.normals.clear();
  m.name = "cylinder";
  return m;
}

Mesh torus(double R, double r, int segmentsU, int segmentsV, const ShapeOptions& o) {
  Mesh m = paramGrid(segmentsU, segmentsV, true, true, [&](double u, double v, glm::dvec3& p, glm::dvec3& n) {
    double phi = 2 * kPi * u + o.warp * std::sin(2 * kPi * u), th = 2 * kPi * v;
    n = glm::dvec3(std::cos(th) * std::cos(phi), std::cos(th) * std::sin(phi), std::sin(th));
    p = glm::dvec3(R * std::cos(phi), R * std::sin(phi), 0) + r * n;
  }, ShapeOptions{o.jitter, o.randomDiagonals, true, o.seed, 0.0});
  if (!o.analyticNormals) m.normals.clear();
  m.name = "torus";
  return m;
}

Mesh ellipsoid(double a, double b, double c, int subdivisions, const ShapeOptions& o) {
  Mesh m = unitIcosphere(subdivisions, o);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    glm::dvec3 s(m.positions[i]);
    glm::dvec3 p(a * s.x, b * s.y, c * s.z);
    m.positions[i] = glm::vec3(p);
    m.normals[i] = glm::vec3(glm::normalize(glm::dvec3(p.x / (a * a), p.y / (b * b), p.z / (c * c))));
  }
  if (!o.analyticNormals) m.normals.clear();
  m.name = "ellipsoid";
  return m;
}

Mesh saddlePatch(double h, int n, const ShapeOptions& o) {
  Mesh m = paramGrid(n, n, false, false, [&](double u, double v, glm::dvec3& p, glm::dvec3& nn) {
    double x = -h + 2 * h * u, y = -h + 2 * h * v;
    p = glm::dvec3(x, y, 0.5 * (x * x - y * y));
    nn = glm::dvec3(-x, y, 1.0);
  }, ShapeOptions{o.jitter, o.randomDiagonals, true, o.seed, 0.0});
  if (!o.analyticNormals) m.normals.clear();
  m.name = "saddle";
  return m;
}

Mesh planeGrid(double h, int n, const ShapeOptions& o) {
  Mesh m = paramGrid(n, n, false, false, [&](double u, double v, glm::dvec3& p, glm::dvec3& nn) {
    p = glm::dvec3(-h + 2 * h * u, -h + 2 * h * v, 0);
    nn = glm::dvec3(0, 0, 1);
  }, ShapeOptions{o.jitter, o.randomDiagonals, true, o.seed, 0.0});
  if (!o.analyticNormals) m.normals.clear();
  m.name = "plane";
  return m;
}

Mesh subdividedMesh(const Mesh& m, int levels) { return subdivideMidpoint(m, levels); }

bool readCurvaturePly(const std::string& path, PlyFile& out, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = "cannot open " + path;
    return false;
  }
  std::string line;
  size_t nv = 0, nf = 0;
  std::string element;
  bool faceListOk = false;
  if (!std::getline(f, line) || line != "ply") {
    error = "no ply magic";
    return false;
  }
  while (std::getline(f, line)) {
    if (line == "end_header") break;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian") {
        error = "format is " + fmt;
        return false;
      }
    } else if (word == "element") {
      size_t n = 0;
      ls >> element >> n;
      (element == "vertex" ? nv : nf) = n;
    } else if (word == "property") {
      std::string type, name;
      ls >> type;
      if (type == "list") {
        std::string ct, it;
        ls >> ct >> it >> name;
        faceListOk = element == "face" && ct == "uchar" && it == "int" && name == "vertex_indices";
      } else {
        ls >> name;
        if (element != "vertex" || type != "float") {
          error = "unexpected property " + type + " " + name;
          return false;
        }
        out.vertexProperties.push_back(name);
      }
    }
  }
  if (line != "end_header" || !faceListOk) {
    error = "bad header";
    return false;
  }
  out.vertices.assign(nv, std::vector<float>(out.vertexProperties.size()));
  for (auto& v : out.vertices)
    for (float& x : v) {
      unsigned char b[4];
      if (!f.read(reinterpret_cast<char*>(b), 4)) {
        error = "truncated vertex data";
        return false;
      }
      uint32_t u = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
      std::memcpy(&x, &u, 4);
    }
  for (size_t i = 0; i < nf; ++i) {
    unsigned char count = 0;
    if (!f.read(reinterpret_cast<char*>(&count), 1) || count != 3) {
      error = "face is not a triangle or truncated";
      return false;
    }
    for (int k = 0; k < 3; ++k) {
      unsigned char b[4];
      if (!f.read(reinterpret_cast<char*>(b), 4)) {
        error = "truncated face data";
        return false;
      }
      out.indices.push_back(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24);
    }
  }
  char extra;
  if (f.read(&extra, 1)) {
    error = "trailing bytes after the last face";
    return false;
  }
  return true;
}

Principal sphereCurvature(double r) { return {1.0 / r, 1.0 / r}; }
Principal cylinderCurvature(double r) { return {1.0 / r, 0.0}; }

Principal torusCurvature(double R, double r, const glm::dvec3& p) {
  double rho = std::hypot(p.x, p.y);
  double around = (rho - R) / (r * rho);  // cos(v) / (R + r cos(v)), negative on the inside
  double tube = 1.0 / r;
  return {std::max(tube, around), std::min(tube, around)};
}

Principal ellipsoidCurvature(double a, double b, double c, const glm::dvec3& p) {
  double h2 = p.x * p.x / (a * a * a * a) + p.y * p.y / (b * b * b * b) + p.z * p.z / (c * c * c * c);
  double h = std::sqrt(h2), abc2 = a * a * b * b * c * c;
  double K = 1.0 / (abc2 * h2 * h2);
  double H = (a * a + b * b + c * c - glm::dot(p, p)) / (2.0 * abc2 * h2 * h);
  double d = std::sqrt(std::max(0.0, H * H - K));
  return {H + d, H - d};
}

Principal saddleCurvature(const glm::dvec3& p) {
  double W2 = 1.0 + p.x * p.x + p.y * p.y, W = std::sqrt(W2);
  double K = -1.0 / (W2 * W2);
  double H = (p.x * p.x - p.y * p.y) / (2.0 * W2 * W);
  double d = std::sqrt(std::max(0.0, H * H - K));
  return {H + d, H - d};
}

} // namespace ar::test
