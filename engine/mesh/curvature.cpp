#include "engine/mesh/curvature.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>
#include <system_error>
#include <vector>

#include "engine/mesh/parallel.hpp"

namespace ar {

namespace {

struct FaceFrame {
  glm::dvec3 t, b, n;
};

// The face's tangent frame: t along the edge opposite corner 0, n the geometric normal
// turned towards the vertex normals (so that a face of an inconsistently oriented patch
// still rotates the vertex frames by less than 90 degrees).
FaceFrame faceFrame(const glm::dvec3 p[3], const glm::dvec3 vn[3]) {
  FaceFrame fr;
  glm::dvec3 e0 = p[2] - p[1], e1 = p[0] - p[2];
  fr.n = glm::normalize(glm::cross(e0, e1));
  if (glm::dot(fr.n, vn[0] + vn[1] + vn[2]) < 0.0) fr.n = -fr.n;
  fr.t = glm::normalize(e0);
  fr.b = glm::cross(fr.n, fr.t);
  return fr;
}

// Rotates the frame (u, v) about u × v onto the plane whose normal is `to` (the smallest
// rotation taking the old normal to the new one).
void rotateFrame(glm::dvec3& u, glm::dvec3& v, const glm::dvec3& to) {
  glm::dvec3 from = glm::cross(u, v);
  double ndot = glm::dot(from, to);
  if (ndot <= -1.0) {
    u = -u;
    v = -v;
    return;
  }
  glm::dvec3 perp = to - ndot * from;
  glm::dvec3 dperp = (from + to) / (1.0 + ndot);
  u -= dperp * glm::dot(u, perp);
  v -= dperp * glm::dot(v, perp);
}

} // namespace

void tangentFrame(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v) {
  double sign = std::copysign(1.0, n.z);
  double a = -1.0 / (sign + n.z);
  double b = n.x * n.y * a;
  u = glm::dvec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
  v = glm::dvec3(b, sign + n.y * n.y * a, -n.y);
}

glm::dvec3 mixedVoronoiAreas(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  glm::dvec3 ab = b - a, ac = c - a, bc = c - b;
  double cross = glm::length(glm::cross(ab, ac));
  double area = 0.5 * cross;
  double da = glm::dot(ab, ac), db = glm::dot(-ab, bc), dc = glm::dot(ac, bc);  // cosines × lengths
  if (da < 0.0) return {area / 2, area / 4, area / 4};
  if (db < 0.0) return {area / 4, area / 2, area / 4};
  if (dc < 0.0) return {area / 4, area / 4, area / 2};
  if (!(cross > 0.0)) return glm::dvec3(0.0);
  // Non-obtuse: A_a = (|ab|² cot C + |ac|² cot B) / 8, cot X = (cos·lengths) / |cross|.
  double cotA = da / cross, cotB = db / cross, cotC = dc / cross;
  double lab = glm::dot(ab, ab), lac = glm::dot(ac, ac), lbc = glm::dot(bc, bc);
  return {(lab * cotC + lac * cotB) / 8, (lab * cotC + lbc * cotA) / 8,
          (lac * cotB + lbc * cotA) / 8};
}

WeldedCurvatures estimateCurvatures(const WeldedMesh& w, unsigned threads) {
  const size_t nf = w.triangleCount(), nv = w.vertexCount();
  WeldedCurvatures out;

  // 1. Per face: II in the face frame (e, f, g) and the three corner weights.
  detail::ScratchVector<double> form(3 * nf), weight(3 * nf);
  detail::ScratchVector<uint8_t> singular(nf);
  unsigned tf = detail::resolveThreadCount(threads, nf);
  detail::parallelFor(nf, tf, [&](size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      glm::dvec3 p[3], vn[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = w.positions[w.triangles[3 * f + k]];
        vn[k] = w.normals[w.triangles[3 * f + k]];
      }
      FaceFrame fr = faceFrame(p, vn);
      double w00 = 0, w01 = 0, w22 = 0, m0 = 0, m1 = 0, m2 = 0;
      for (int j = 0; j < 3; ++j) {
        // Edge opposite corner j, from corner j+1 to corner j+2, and the normal change along it.
        glm::dvec3 e = p[(j + 2) % 3] - p[(j + 1) % 3];
        glm::dvec3 dn = vn[(j + 2) % 3] - vn[(j + 1) % 3];
        double u = glm::dot(e, fr.t), v = glm::dot(e, fr.b);
        double dnu = glm::dot(dn, fr.t), dnv = glm::dot(dn, fr.b);
        w00 += u * u;
        w01 += u * v;
        w22 += v * v;
        m0 += dnu * u;
        m1 += dnu * v + dnv * u;
        m2 += dnv * v;
      }
      // Normal equations [[w00, w01, 0], [w01, w00 + w22, w01], [0, w01, w22]] (e f g) = m,
      // solved by Cramer's rule (the matrix is symmetric positive definite unless the
      // triangle is degenerate).
      double a = w00, b = w01, c = w00 + w22, d = w22;
      double det = a * (c * d - b * b) - b * (b * d);
      double scale = (w00 + w22) * (w00 + w22) * (w00 + w22);
      glm::dvec3 corner = mixedVoronoiAreas(p[0], p[1], p[2]);
      // Needles: below 1e-6 of its scale the system's determinant is dominated by rounding
      // in float, and the fit by noise in double. One threshold for both paths, so that the
      // GPU estimator (glsl/curvature_face_tensor.comp) leaves out the same faces.
      if (!(std::abs(det) > 1e-6 * scale) || !std::isfinite(det)) {
        singular[f] = 1;
        form[3 * f] = form[3 * f + 1] = form[3 * f + 2] = 0.0;
        weight[3 * f] = weight[3 * f + 1] = weight[3 * f + 2] = 0.0;
        continue;
      }
      double ee = (m0 * (c * d - b * b) - b * (m1 * d - b * m2)) / det;
      double ff = (a * (m1 * d - b * m2) - m0 * (b * d)) / det;
      double gg = (a * (c * m2 - b * m1) - b * (b * m2) + m0 * (b * b)) / det;
      bool ok = std::isfinite(ee) && std::isfinite(ff) && std::isfinite(gg) &&
                std::isfinite(corner.x) && std::isfinite(corner.y) && std::isfinite(corner.z);
      form[3 * f] = ok ? ee : 0.0;
      form[3 * f + 1] = ok ? ff : 0.0;
      form[3 * f + 2] = ok ? gg : 0.0;
      for (int k = 0; k < 3; ++k) weight[3 * f + k] = ok ? corner[k] : 0.0;
      singular[f] = !ok;
    }
  });
  for (uint8_t s : singular) out.singularFaces += s;

  // 2–3. Per vertex: gather the faces' forms in the vertex frame, average, diagonalize.
  out.k1.resize(nv);
  out.k2.resize(nv);
  out.area.resize(nv);
  out.d1.resize(nv);
  out.d2.resize(nv);
  unsigned tv = detail::resolveThreadCount(threads, nv);
  detail::parallelFor(nv, tv, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      glm::dvec3 n = w.normals[v], u, t2;
      tangentFrame(n, u, t2);
      double ku = 0, kuv = 0, kv = 0, wsum = 0;
      for (uint32_t k = w.cornerOffsets[v]; k < w.cornerOffsets[v + 1]; ++k) {
        uint32_t c = w.corners[k], f = c / 3;
        double wt = weight[c];
        if (!(wt > 0.0)) continue;
        glm::dvec3 p[3], vn[3];
        for (int i = 0; i < 3; ++i) {
          p[i] = w.positions[w.triangles[3 * f + i]];
          vn[i] = w.normals[w.triangles[3 * f + i]];
        }
        FaceFrame fr = faceFrame(p, vn);
        glm::dvec3 ru = u, rv = t2;
        rotateFrame(ru, rv, fr.n);
        double u1 = glm::dot(ru, fr.t), v1 = glm::dot(ru, fr.b);
        double u2 = glm::dot(rv, fr.t), v2 = glm::dot(rv, fr.b);
        double e = form[3 * f], ff = form[3 * f + 1], g = form[3 * f + 2];
        ku += wt * (e * u1 * u1 + 2.0 * ff * u1 * v1 + g * v1 * v1);
        kuv += wt * (e * u1 * u2 + ff * (u1 * v2 + u2 * v1) + g * v1 * v2);
        kv += wt * (e * u2 * u2 + 2.0 * ff * u2 * v2 + g * v2 * v2);
        wsum += wt;
      }
      out.area[v] = wsum;
      double k1 = 0, k2 = 0, theta = 0;
      if (wsum > 0.0) {
        ku /= wsum;
        kuv /= wsum;
        kv /= wsum;
        double mean = 0.5 * (ku + kv), half = 0.5 * (ku - kv);
        double r = std::hypot(half, kuv);
        k1 = mean + r;
        k2 = mean - r;
        theta = 0.5 * std::atan2(kuv, half);  // direction of the larger eigenvalue
      }
      if (!std::isfinite(k1) || !std::isfinite(k2) || !std::isfinite(theta)) k1 = k2 = theta = 0.0;
      out.k1[v] = k1;
      out.k2[v] = k2;
      double cs = std::cos(theta), sn = std::sin(theta);
      out.d1[v] = cs * u + sn * t2;
      out.d2[v] = -sn * u + cs * t2;
    }
  });
  return out;
}

namespace {

// Solves the symmetric positive definite system A x = b (n ≤ 9, row-major n × n) by
// Cholesky; false when a pivot falls below 1e-10 of the largest diagonal entry (the
// neighbourhood does not determine the fit).
bool solveSpd(double* A, double* b, int n) {
  double dmax = 0.0;
  for (int i = 0; i < n; ++i) dmax = std::max(dmax, A[i * n + i]);
  if (!(dmax > 0.0)) return false;
  for (int j = 0; j < n; ++j) {
    double d = A[j * n + j];
    for (int k = 0; k < j; ++k) d -= A[j * n + k] * A[j * n + k];
    if (!(d > 1e-10 * dmax)) return false;
    double l = std::sqrt(d);
    A[j * n + j] = l;
    for (int i = j + 1; i < n; ++i) {
      double s = A[i * n + j];
      for (int k = 0; k < j; ++k) s -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = s / l;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= A[i * n + k] * b[k];
    b[i] = s / A[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {  // Lᵀ x = y
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= A[k * n + i] * b[k];
    b[i] = s / A[i * n + i];
  }
  return true;
}

// The jet fit at one welded vertex (estimateJetCurvatures()): in the fit's frame (tu, tv, n),
// the height field's gradient (px, py) and second derivatives (fxx, fxy, fyy).
struct JetFit {
  glm::dvec3 tu, tv, n;
  double px = 0, py = 0, fxx = 0, fxy = 0, fyy = 0;
};

class JetFitter {
 public:
  explicit JetFitter(const WeldedMesh& w) : w_(w), stamp_(w.vertexCount(), UINT32_MAX) {}

  // Two fits over one neighbourhood: the plain jet in the welded normal's frame gives the
  // surface normal; the second, in that normal's frame, fits the circle-corrected height
  // (solve()). A failed second fit keeps the first.
  bool fit(uint32_t v, JetFit& out) {
    if (!gather(v)) return false;
    if (!solve(v, w_.normals[v], false, out)) return false;
    glm::dvec3 n = out.n - out.px * out.tu - out.py * out.tv;
    double len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len)) return true;
    JetFit refined;
    if (solve(v, n / len, true, refined)) out = refined;
    return true;
  }

 private:
  // Neighbourhood: whole rings, breadth first (2 rings, more up to 4 while fewer than 12).
  bool gather(uint32_t v) {
    constexpr size_t kMinNeighbours = 12;
    constexpr int kMaxRings = 4;
    if (!w_.referenced(v)) return false;
    ring_.assign(1, v);
    stamp_[v] = v;
    size_t ringBegin = 0;
    for (int r = 0; r < kMaxRings; ++r) {
      size_t ringEnd = ring_.size();
      for (size_t i = ringBegin; i < ringEnd; ++i) {
        uint32_t a = ring_[i];
        for (uint32_t k = w_.neighbourOffsets[a]; k < w_.neighbourOffsets[a + 1]; ++k) {
          uint32_t b = w_.neighbours[k];
          if (stamp_[b] == v) continue;
          stamp_[b] = v;
          ring_.push_back(b);
        }
      }
      ringBegin = ringEnd;
      if (r >= 1 && ring_.size() - 1 >= kMinNeighbours) break;
      if (ring_.size() == ringEnd) break;  // nothing more to reach
    }
    return ring_.size() - 1 >= 6;
  }

  // Weighted least squares of z = c1 x + c2 y + c3 x² + c4 xy + c5 y² + cubic terms in the
  // frame of unit normal n. With `circle`, each neighbour's height z is replaced by
  // z (x² + y²) / (x² + y² + z²): the height at (x, y) of the parabola whose curvature is
  // that of the circle tangent to the plane at the vertex through the neighbour. A sphere
  // then fits exactly and a tube's cross-section nearly, so the quadric terms no longer
  // absorb the circle's quartic term (the truncation error of the plain jet on coarse
  // rings: 2.0% / 9.1% on the 3:1 thin torus, 0.14% / 1.2% corrected). It is only valid
  // where the plane is nearly tangent, hence the first, plain fit.
  bool solve(uint32_t v, const glm::dvec3& n, bool circle, JetFit& out) {
    const size_t count = ring_.size() - 1;
    out.n = n;
    const glm::dvec3 p0 = w_.positions[v];
    tangentFrame(out.n, out.tu, out.tv);
    local_.clear();
    double r2 = 0.0;
    for (size_t i = 1; i < ring_.size(); ++i) {
      glm::dvec3 d = w_.positions[ring_[i]] - p0;
      local_.emplace_back(glm::dot(d, out.tu), glm::dot(d, out.tv), glm::dot(d, out.n));
      r2 += glm::dot(d, d);
    }
    const double h = std::sqrt(r2 / double(count));
    if (!(h > 0.0) || !std::isfinite(h)) return false;
    const int m = count >= 12 ? 9 : 5;
    double A[81] = {}, b[9] = {};
    for (const glm::dvec3& q : local_) {
      double x = q.x / h, y = q.y / h, z = q.z / h;
      // Gaussian weight, σ = h/2. Measured (test_curvature_accuracy.cpp, docs/OBJECT_SPACE.md):
      // wider weights are less accurate on clean irregular meshes, narrower ones more
      // sensitive to noise.
      double wt = std::exp(-2.0 * (x * x + y * y + z * z));
      double planar = x * x + y * y;
      double height = circle && planar > 0.0 ? z * planar / (planar + z * z) : z;
      double row[9] = {x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y};
      for (int i = 0; i < m; ++i) {
        b[i] += wt * row[i] * height;
        for (int j = 0; j <= i; ++j) A[i * m + j] += wt * row[i] * row[j];
      }
    }
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < i; ++j) A[j * m + i] = A[i * m + j];
    if (!solveSpd(A, b, m)) return false;
    // Height field z(x, y) in world units: z_x, z_y dimensionless, second derivatives / h.
    out.px = b[0];
    out.py = b[1];
    out.fxx = 2.0 * b[2] / h;
    out.fxy = b[3] / h;
    out.fyy = 2.0 * b[4] / h;
    return std::isfinite(out.px) && std::isfinite(out.py) && std::isfinite(out.fxx) && std::isfinite(out.fxy) &&
           std::isfinite(out.fyy);
  }

  const WeldedMesh& w_;
  std::vector<uint32_t> stamp_;  // which vertex last visited a vertex
  std::vector<uint32_t> ring_;
  std::vector<glm::dvec3> local_;
};

} // namespace

WeldedCurvatures estimateJetCurvatures(const WeldedMesh& w, unsigned threads) {
  WeldedCurvatures out = estimateCurvatures(w, threads);  // fallback values and the areas
  const size_t nv = w.vertexCount();
  unsigned tv = detail::resolveThreadCount(threads, nv);
  detail::parallelRanges(nv, tv, [&](unsigned, size_t begin, size_t end) {
    JetFitter fitter(w);  // its stamps are the size of the mesh: one per thread
    JetFit j;
    for (size_t v = begin; v < end; ++v) {
      if (!fitter.fit(uint32_t(v), j)) continue;
      const double px = j.px, py = j.py;
      const double s = std::sqrt(1.0 + px * px + py * py);
      // First fundamental form E F G, second L M N (normal (−px, −py, 1)/s, i.e. towards n);
      // the shape operator with convex positive is −I⁻¹ II.
      const double E = 1.0 + px * px, F = px * py, G = 1.0 + py * py;
      const double L = j.fxx / s, M = j.fxy / s, N = j.fyy / s;
      const double det = E * G - F * F;
      const double w00 = -(G * L - F * M) / det, w01 = -(G * M - F * N) / det;
      const double w10 = -(E * M - F * L) / det, w11 = -(E * N - F * M) / det;
      const double mean = 0.5 * (w00 + w11);
      const double disc = std::sqrt(std::max(0.0, 0.25 * (w00 - w11) * (w00 - w11) + w01 * w10));
      const double k1 = mean + disc, k2 = mean - disc;
      if (!std::isfinite(k1) || !std::isfinite(k2)) continue;
      // Eigenvector of W for k1 in (x, y): (W − k1) e = 0.
      double ex = w01, ey = k1 - w00;
      double fx = k1 - w11, fy = w10;
      if (fx * fx + fy * fy > ex * ex + ey * ey) {
        ex = fx;
        ey = fy;
      }
      // The fit's frame is the jet normal's; the directions are reported in the tangent
      // plane of the welded normal, which the mesh keeps.
      const glm::dvec3 n0 = w.normals[v];
      glm::dvec3 d1 = ex * j.tu + ey * j.tv;
      d1 -= glm::dot(d1, n0) * n0;
      double len = glm::length(d1);
      if (len > 1e-300 && std::isfinite(len)) {
        d1 /= len;
      } else {
        glm::dvec3 tv;
        tangentFrame(n0, d1, tv);
      }
      out.k1[v] = k1;
      out.k2[v] = k2;
      out.d1[v] = d1;
      out.d2[v] = glm::cross(n0, d1);
    }
  });
  return out;
}

detail::ScratchVector<glm::dvec3> estimateJetNormals(const WeldedMesh& w, unsigned threads) {
  detail::ScratchVector<glm::dvec3> out = w.normals;
  const size_t nv = w.vertexCount();
  unsigned tv = detail::resolveThreadCount(threads, nv);
  detail::parallelRanges(nv, tv, [&](unsigned, size_t begin, size_t end) {
    JetFitter fitter(w);  // its stamps are the size of the mesh: one per thread
    JetFit j;
    for (size_t v = begin; v < end; ++v) {
      if (!fitter.fit(uint32_t(v), j)) continue;
      glm::dvec3 n = glm::normalize(j.n - j.px * j.tu - j.py * j.tv);
      if (std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z)) out[v] = n;
    }
  });
  return out;
}

Result<void> computeCurvatures(Mesh& mesh, const CurvatureOptions& options) {
  try {
    RepairOptions repair = options.repair;
    if (repair.threads == 0) repair.threads = options.threads;
    AR_TRY(repairMesh(mesh, repair));
    auto welded = buildWeldedMesh(mesh, options.threads);
    if (!welded) return welded.error();
    const WeldedMesh& w = *welded;
    WeldedCurvatures wc = options.estimator == CurvatureEstimator::Quadric
                              ? estimateJetCurvatures(w, options.threads)
                              : estimateCurvatures(w, options.threads);
    if (wc.singularFaces)
      addWarning(mesh.report, std::to_string(wc.singularFaces) +
                                  " faces with a singular curvature fit (needle triangles) left out");

    // Mesh's arrays are std::vectors: resize() zero-fills them (and faults their fresh pages
    // in) on the calling thread. Two at a time, so that at 2.2M vertices the 71 MB do not
    // take one thread 40 ms while the others wait.
    const size_t n = mesh.positions.size();
    detail::parallelRanges(2, std::min(2u, detail::resolveThreadCount(options.threads, n, 65536)), [&](unsigned, size_t b, size_t e) {
      for (size_t half = b; half < e; ++half) {
        (half ? mesh.k2 : mesh.k1).resize(n);
        (half ? mesh.d2 : mesh.d1).resize(n);
      }
    });
    detail::parallelFor(n, detail::resolveThreadCount(options.threads, n, 4096), [&](size_t b, size_t e) {
      for (size_t v = b; v < e; ++v) {
        const uint32_t i = w.vertexOf[v];
        mesh.k1[v] = float(wc.k1[i]);
        mesh.k2[v] = float(wc.k2[i]);
        mesh.d1[v] = glm::vec3(wc.d1[i]);
        mesh.d2[v] = glm::vec3(wc.d2[i]);
      }
    });

    // Feature size: median length over unique welded edges.
    mesh.featureSize = float(medianWeldedEdgeLength(w, options.threads));

    // Auto alpha: nearest-rank 90th percentile over the welded vertices faces use.
    const size_t m = w.vertexCount();
    const unsigned tm = detail::resolveThreadCount(options.threads, m, 4096);
    detail::ScratchVector<double> mags(m);
    mags.resize(detail::parallelCompact(
        m, tm, [&](size_t i) { return w.referenced(uint32_t(i)); },
        [&](size_t i, size_t slot) { mags[slot] = std::max(std::abs(wc.k1[i]), std::abs(wc.k2[i])); }));
    double alpha = 0.0;
    if (!mags.empty()) {
      const size_t rank = size_t(std::ceil(0.9 * double(mags.size()))) - 1;
      alpha = detail::parallelSelectNonNegative(mags, rank, tm);
    }
    double diag = glm::length(glm::dvec3(mesh.boundsMax) - glm::dvec3(mesh.boundsMin));
    if (!(alpha > 0.0) || !std::isfinite(float(alpha))) alpha = diag > 0.0 ? 1.0 / diag : 1.0;
    mesh.autoAlpha = float(alpha);
    return {};
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while estimating curvatures");
  } catch (const std::system_error& e) {
    return makeError(ErrorCode::Internal, std::string("could not start worker threads: ") + e.what());
  }
}

} // namespace ar
