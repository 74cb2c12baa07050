#include "engine/mesh/mesh_repair.hpp"

#include "engine/mesh/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <new>

namespace ar {

namespace {

bool finite(const glm::vec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

uint64_t edgeKey(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(a) << 32) | b;
}

struct TriKey {
  uint32_t v[3];
  bool operator==(const TriKey& o) const {
    return v[0] == o.v[0] && v[1] == o.v[1] && v[2] == o.v[2];
  }
};
std::string plural(uint32_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The corners (3·face + k) of each vertex of a triangle list, ascending (a counting sort
// keeps the order): vertex v's are corners[offsets[v] .. offsets[v + 1]).
struct CornerIndex {
  std::vector<uint32_t> offsets, corners;
};

CornerIndex cornerIndex(const std::vector<uint32_t>& tris, size_t vertexCount, unsigned threads) {
  CornerIndex ci;
  ci.offsets.assign(vertexCount + 1, 0);
  ci.corners.resize(tris.size());
  // One histogram of vertexCount counts per thread: at most as many threads as there are
  // corners per vertex (≈ 6 on a closed mesh), so that they take no more than `corners`.
  const unsigned tn = std::min(detail::resolveThreadCount(threads, tris.size(), 4096),
                               static_cast<unsigned>(std::max<size_t>(1, tris.size() / std::max<size_t>(vertexCount, 1))));
  // A counting sort with one histogram per contiguous range of corners: range t's corners of
  // vertex v go after those of ranges 0..t−1, so the order stays ascending.
  std::vector<std::vector<uint32_t>> count(tn);
  detail::parallelRanges(tris.size(), tn, [&](unsigned t, size_t b, size_t e) {
    count[t].assign(vertexCount, 0);
    for (size_t c = b; c < e; ++c) ++count[t][tris[c]];
  });
  uint32_t at = 0;
  for (size_t v = 0; v < vertexCount; ++v) {
    ci.offsets[v] = at;
    for (unsigned t = 0; t < tn; ++t) {
      const uint32_t n = count[t][v];
      count[t][v] = at;  // range t's first slot for v
      at += n;
    }
  }
  ci.offsets[vertexCount] = at;
  detail::parallelRanges(tris.size(), tn, [&](unsigned t, size_t b, size_t e) {
    std::vector<uint32_t>& fill = count[t];
    for (size_t c = b; c < e; ++c) ci.corners[fill[tris[c]]++] = uint32_t(c);
  });
  return ci;
}

// Counts vertices whose incident faces split into more than one edge-connected fan
// (a "bow tie"): union-find over the faces around each vertex (`around`: cornerIndex(tris)).
uint32_t countNonManifoldVertices(const std::vector<uint32_t>& tris, const CornerIndex& around, unsigned threads) {
  const size_t vertexCount = around.offsets.size() - 1;
  // Each vertex on its own: a count per range, summed.
  const unsigned tn = detail::resolveThreadCount(threads, vertexCount, 4096);
  std::vector<uint32_t> counts(tn, 0);
  detail::parallelRanges(vertexCount, tn, [&](unsigned t, size_t vb, size_t ve) {
    std::vector<uint32_t> parent;
    std::vector<std::pair<uint32_t, uint32_t>> others;
    uint32_t count = 0;
    for (size_t v = vb; v < ve; ++v) {
      uint32_t b = around.offsets[v], e = around.offsets[v + 1];
      if (e - b < 2) continue;
      parent.resize(e - b);
      for (uint32_t i = 0; i < e - b; ++i) parent[i] = i;
      auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      // Two faces around v are in the same fan when they share an edge (v, x). Valences are
      // small, so a sorted list of (x, face) pairs beats a hash map here.
      others.clear();
      for (uint32_t i = b; i < e; ++i) {
        uint32_t f = around.corners[i] / 3;
        for (int k = 0; k < 3; ++k) {
          uint32_t x = tris[3 * f + k];
          if (x != v) others.emplace_back(x, i - b);
        }
      }
      std::sort(others.begin(), others.end());
      for (size_t i = 1; i < others.size(); ++i)
        if (others[i].first == others[i - 1].first) parent[find(others[i].second)] = find(others[i - 1].second);
      uint32_t roots = 0;
      for (uint32_t i = 0; i < e - b; ++i) roots += find(i) == i;
      count += roots > 1;
    }
    counts[t] = count;
  });
  uint32_t total = 0;
  for (uint32_t c : counts) total += c;
  return total;
}

std::vector<glm::dvec3> angleWeightedNormals(const std::vector<glm::dvec3>& positions,
                                             const std::vector<uint32_t>& triangles, const CornerIndex& around,
                                             std::vector<uint8_t>* valid, unsigned threads);

} // namespace

void addWarning(MeshReport& report, const std::string& line) {
  if (std::find(report.warnings.begin(), report.warnings.end(), line) == report.warnings.end())
    report.warnings.push_back(line);
}

std::vector<uint32_t> weldPositions(const std::vector<glm::vec3>& positions, double tolerance,
                                    const std::vector<uint8_t>& eligible, unsigned threads) {
  const size_t n = positions.size();
  std::vector<uint32_t> rep(n);
  for (size_t i = 0; i < n; ++i) rep[i] = uint32_t(i);
  auto ok = [&](size_t i) { return (eligible.empty() || eligible[i]) && finite(positions[i]); };

  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  bool any = false;
  for (size_t i = 0; i < n; ++i)
    if (ok(i)) {
      lo = glm::min(lo, glm::dvec3(positions[i]));
      hi = glm::max(hi, glm::dvec3(positions[i]));
      any = true;
    }
  if (!any) return rep;
  // Cells four tolerances wide: a partner can only lie in a neighbouring cell along an axis
  // where the vertex is within one tolerance of the cell's face, so most lookups touch one
  // cell. The cell is widened when the box would need more than 2^20 cells per axis.
  double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  double cell = std::max({4.0 * tolerance, extent / double(1 << 20), 1e-300});
  const double edge = tolerance / cell;
  const double tol2 = tolerance * tolerance;

  auto scaled = [&](const glm::vec3& p) { return (glm::dvec3(p) - lo) / cell; };
  auto cellOf = [&](const glm::dvec3& q) {
    return glm::ivec3(int(std::floor(q.x)), int(std::floor(q.y)), int(std::floor(q.z)));
  };
  auto key = [](glm::ivec3 c) {
    return (uint64_t(uint32_t(c.x + 1) & 0x1FFFFF) << 42) |
           (uint64_t(uint32_t(c.y + 1) & 0x1FFFFF) << 21) | uint64_t(uint32_t(c.z + 1) & 0x1FFFFF);
  };
  // The sequential rule (vertex i merges into the lowest-index earlier vertex within
  // tolerance that was not itself merged) in two steps: first, in parallel, every eligible
  // vertex's earlier neighbours within tolerance, whatever they became, looked up in the
  // (cell, index)-sorted list of eligible vertices; then, in index order, the rule applied to
  // those lists alone. Only vertices with a partner (split copies) take part in the second.
  const unsigned tn = detail::resolveThreadCount(threads, n, 4096);
  std::vector<uint64_t> keyOf(n, UINT64_MAX);
  detail::parallelFor(n, tn, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      if (ok(i)) keyOf[i] = key(cellOf(scaled(positions[i])));
  });
  std::vector<std::pair<uint64_t, uint32_t>> cells;
  cells.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (keyOf[i] != UINT64_MAX) cells.emplace_back(keyOf[i], uint32_t(i));
  detail::parallelSort(cells.begin(), cells.end(), tn);  // (key, index): no ties
  // Each occupied cell's run in `cells`, found through an open-addressing table (built once,
  // read by every thread): a lookup costs a probe or two instead of a binary search.
  struct Run {
    uint64_t key = UINT64_MAX;
    uint32_t begin = 0, end = 0;
  };
  size_t slots = 16;
  while (slots < 2 * cells.size()) slots *= 2;
  std::vector<Run> table(slots);
  auto slotOf = [&](uint64_t k) { return size_t((k * 0x9E3779B97F4A7C15ull) >> 17) & (slots - 1); };
  for (size_t b = 0; b < cells.size();) {
    size_t e = b;
    while (e < cells.size() && cells[e].first == cells[b].first) ++e;
    size_t h = slotOf(cells[b].first);
    while (table[h].key != UINT64_MAX) h = (h + 1) & (slots - 1);
    table[h] = {cells[b].first, uint32_t(b), uint32_t(e)};
    b = e;
  }
  auto runOf = [&](uint64_t k) -> const Run* {
    for (size_t h = slotOf(k);; h = (h + 1) & (slots - 1)) {
      if (table[h].key == k) return &table[h];
      if (table[h].key == UINT64_MAX) return nullptr;
    }
  };
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> partners(tn);  // (i, j < i) per range
  detail::parallelRanges(n, tn, [&](unsigned t, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      if (keyOf[i] == UINT64_MAX) continue;
      glm::dvec3 q = scaled(positions[i]);
      glm::ivec3 c = cellOf(q);
      glm::ivec3 from, to;
      for (int a = 0; a < 3; ++a) {
        double frac = q[a] - double(c[a]);
        from[a] = frac < edge ? -1 : 0;
        to[a] = frac > 1.0 - edge ? 1 : 0;
      }
      for (int dz = from.z; dz <= to.z; ++dz)
        for (int dy = from.y; dy <= to.y; ++dy)
          for (int dx = from.x; dx <= to.x; ++dx) {
            const Run* run = runOf(key(c + glm::ivec3(dx, dy, dz)));
            if (!run) continue;
            for (uint32_t r = run->begin; r < run->end && cells[r].second < i; ++r) {
              const uint32_t j = cells[r].second;
              glm::dvec3 d = glm::dvec3(positions[j]) - glm::dvec3(positions[i]);
              if (glm::dot(d, d) <= tol2) partners[t].emplace_back(uint32_t(i), j);
            }
          }
    }
  });
  for (const auto& part : partners)  // ranges in index order, each in index order
    for (size_t k = 0; k < part.size();) {
      const uint32_t i = part[k].first;
      uint32_t best = UINT32_MAX;
      for (; k < part.size() && part[k].first == i; ++k) {
        const uint32_t j = part[k].second;
        if (rep[j] == j && j < best) best = j;
      }
      if (best != UINT32_MAX) rep[i] = best;
    }
  return rep;
}

std::vector<glm::dvec3> angleWeightedNormals(const std::vector<glm::dvec3>& positions,
                                             const std::vector<uint32_t>& triangles,
                                             std::vector<uint8_t>* valid, unsigned threads) {
  return angleWeightedNormals(positions, triangles, cornerIndex(triangles, positions.size(), threads), valid, threads);
}

namespace {

std::vector<glm::dvec3> angleWeightedNormals(const std::vector<glm::dvec3>& positions,
                                             const std::vector<uint32_t>& triangles, const CornerIndex& around,
                                             std::vector<uint8_t>* valid, unsigned threads) {
  const size_t nv = positions.size(), nf = triangles.size() / 3;
  const unsigned tn = detail::resolveThreadCount(threads, std::max(nv, nf), 4096);
  // The corner angle from the edge vectors: atan2(|a × b|, a · b) stays accurate near 0 and π.
  auto angle = [](const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
  };
  // Unit face normals (zero for a face without one: it contributes nothing), in parallel.
  std::vector<glm::dvec3> faceNormal(nf, glm::dvec3(0.0));
  detail::parallelFor(nf, tn, [&](size_t b, size_t e) {
    for (size_t f = b; f < e; ++f) {
      const uint32_t* t = &triangles[3 * f];
      glm::dvec3 fn = glm::cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]);
      double len = glm::length(fn);
      if (len > 0.0 && std::isfinite(len)) faceNormal[f] = fn / len;
    }
  });
  // Each vertex gathers its corners in ascending face order: the order (and so the sums, to
  // the bit) of a face-order scatter, independent of the thread count.
  std::vector<glm::dvec3> sum(nv, glm::dvec3(0.0));
  if (valid) valid->assign(nv, 1);
  detail::parallelFor(nv, tn, [&](size_t b, size_t e) {
    for (size_t v = b; v < e; ++v) {
      glm::dvec3 s(0.0);
      for (uint32_t k = around.offsets[v]; k < around.offsets[v + 1]; ++k) {
        const uint32_t c = around.corners[k], f = c / 3;
        if (f >= nf) continue;  // a trailing partial face (a list not of triples) has no normal
        const glm::dvec3& fn = faceNormal[f];
        if (fn == glm::dvec3(0.0)) continue;
        const uint32_t a = triangles[3 * f], bb = triangles[3 * f + 1], cc = triangles[3 * f + 2];
        const glm::dvec3 ab = positions[bb] - positions[a], ac = positions[cc] - positions[a],
                         bc = positions[cc] - positions[bb];
        const int corner = int(c % 3);
        const double w = corner == 0 ? angle(ab, ac) : corner == 1 ? angle(bc, -ab) : angle(-ac, -bc);
        s += w * fn;
      }
      double len = glm::length(s);
      if (len > 0.0 && std::isfinite(len)) {
        sum[v] = s / len;
      } else {
        sum[v] = glm::dvec3(0, 0, 1);
        if (valid) (*valid)[v] = 0;
      }
    }
  });
  return sum;
}

} // namespace

Result<void> repairMesh(Mesh& mesh, const RepairOptions& options) {
  try {
    MeshReport& rep = mesh.report;
    const size_t n = mesh.positions.size();
    if (n == 0) return makeError(ErrorCode::InvalidMesh, "mesh '" + mesh.name + "' has no vertices");
    if (n >= UINT32_MAX) return makeError(ErrorCode::InvalidMesh, "mesh has too many vertices");
    if (mesh.indices.size() % 3 != 0)
      return makeError(ErrorCode::InvalidMesh,
                       "index count " + std::to_string(mesh.indices.size()) + " is not a multiple of 3");
    if (mesh.indices.empty())
      return makeError(ErrorCode::InvalidMesh, "mesh '" + mesh.name + "' has no faces");

    // Non-finite vertices: move them to a finite point and drop their faces below.
    std::vector<uint8_t> finiteVertex(n, 1);
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    uint32_t nonFinite = 0;
    for (size_t v = 0; v < n; ++v) {
      if (!finite(mesh.positions[v])) {
        finiteVertex[v] = 0;
        ++nonFinite;
      } else {
        lo = glm::min(lo, mesh.positions[v]);
        hi = glm::max(hi, mesh.positions[v]);
      }
    }
    if (nonFinite == n)
      return makeError(ErrorCode::InvalidMesh, "every vertex has a NaN or infinite coordinate");
    if (nonFinite) {
      for (size_t v = 0; v < n; ++v)
        if (!finiteVertex[v]) mesh.positions[v] = lo;
      rep.nonFiniteVertices += nonFinite;
      addWarning(rep, plural(nonFinite, "vertex has", "vertices have") +
                          " NaN/Inf coordinates: moved to the bounding-box corner, their faces dropped");
    }
    mesh.boundsMin = lo;
    mesh.boundsMax = hi;
    const double diag = glm::length(glm::dvec3(hi) - glm::dvec3(lo));

    // Faces with out-of-range indices or non-finite corners.
    std::vector<uint32_t> kept;
    kept.reserve(mesh.indices.size());
    uint32_t invalid = 0;
    for (size_t f = 0; f < mesh.indices.size(); f += 3) {
      const uint32_t* t = &mesh.indices[f];
      bool good = true;
      for (int k = 0; k < 3; ++k) good = good && t[k] < n && finiteVertex[t[k]];
      if (good) kept.insert(kept.end(), t, t + 3);
      else ++invalid;
    }
    if (invalid) {
      rep.droppedInvalidFaces += invalid;
      addWarning(rep, plural(invalid, "face", "faces") +
                          " with out-of-range indices or NaN/Inf corners dropped");
    }

    // Weld every finite vertex (used or not, so that a second pass welds the same way).
    mesh.weldedIndex = weldPositions(mesh.positions, options.weldTolerance * diag, finiteVertex, options.threads);
    uint32_t welded = 0;
    for (size_t v = 0; v < n; ++v) welded += mesh.weldedIndex[v] != v;
    rep.weldedVertices = welded;

    // Degenerate (zero-area after welding) and duplicate faces.
    const double minCross = 1e-12 * diag * diag;
    // Non-degenerate faces with their sorted welded corners; a stable sort of those keys
    // finds duplicates, and the first face (in input order) of each group is kept.
    struct Keyed {
      TriKey key;
      uint32_t face;
    };
    // Per contiguous range of faces, then laid end to end: the order of a sequential loop.
    const size_t faceCount = kept.size() / 3;
    const unsigned tf = detail::resolveThreadCount(options.threads, faceCount, 4096);
    std::vector<std::vector<Keyed>> keyedParts(tf);
    std::vector<uint32_t> degenerateParts(tf, 0);
    detail::parallelRanges(faceCount, tf, [&](unsigned t, size_t fb, size_t fe) {
      std::vector<Keyed>& out = keyedParts[t];
      out.reserve(fe - fb);
      for (size_t face = fb; face < fe; ++face) {
        const size_t f = 3 * face;
        uint32_t w[3] = {mesh.weldedIndex[kept[f]], mesh.weldedIndex[kept[f + 1]],
                         mesh.weldedIndex[kept[f + 2]]};
        glm::dvec3 a(mesh.positions[w[0]]), b(mesh.positions[w[1]]), c(mesh.positions[w[2]]);
        double cross = glm::length(glm::cross(b - a, c - a));
        if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || !(cross > minCross)) {
          ++degenerateParts[t];
          continue;
        }
        TriKey key{{w[0], w[1], w[2]}};
        std::sort(key.v, key.v + 3);
        out.push_back({key, uint32_t(face)});
      }
    });
    std::vector<Keyed> keyed;
    uint32_t degenerate = 0, duplicate = 0;
    {
      size_t total = 0;
      for (const auto& part : keyedParts) total += part.size();
      keyed.reserve(total);
      for (unsigned t = 0; t < tf; ++t) {
        keyed.insert(keyed.end(), keyedParts[t].begin(), keyedParts[t].end());
        degenerate += degenerateParts[t];
        std::vector<Keyed>().swap(keyedParts[t]);
      }
    }
    std::vector<Keyed> order = keyed;
    detail::parallelSort(
        order.begin(), order.end(), detail::resolveThreadCount(options.threads, order.size(), 4096),
        [](const Keyed& x, const Keyed& y) {
          return std::lexicographical_compare(x.key.v, x.key.v + 3, y.key.v, y.key.v + 3);
        },
        /*stable=*/true);
    std::vector<uint8_t> drop(kept.size() / 3, 0);
    for (size_t i = 1; i < order.size(); ++i)
      if (order[i].key == order[i - 1].key) {
        drop[order[i].face] = 1;
        ++duplicate;
      }
    std::vector<uint32_t> clean;
    clean.reserve(keyed.size() * 3);
    for (const Keyed& k : keyed)
      if (!drop[k.face]) clean.insert(clean.end(), &kept[3 * size_t(k.face)], &kept[3 * size_t(k.face)] + 3);
    if (degenerate) {
      rep.droppedDegenerateFaces += degenerate;
      addWarning(rep, plural(degenerate, "zero-area face", "zero-area faces") + " dropped");
    }
    if (duplicate) {
      rep.droppedDuplicateFaces += duplicate;
      addWarning(rep, plural(duplicate, "duplicate face", "duplicate faces") + " dropped");
    }
    if (clean.empty())
      return makeError(ErrorCode::InvalidMesh,
                       "mesh '" + mesh.name + "' has no usable face (all " +
                           std::to_string(mesh.indices.size() / 3) +
                           " are degenerate, duplicate or invalid)");
    mesh.indices.swap(clean);

    // Topology on the welded faces.
    const unsigned te = detail::resolveThreadCount(options.threads, mesh.indices.size(), 4096);
    std::vector<uint32_t> wtris(mesh.indices.size());
    std::vector<uint64_t> edges(wtris.size());
    detail::parallelFor(wtris.size() / 3, te, [&](size_t fb, size_t fe) {
      for (size_t f = 3 * fb; f < 3 * fe; f += 3) {
        for (int k = 0; k < 3; ++k) wtris[f + k] = mesh.weldedIndex[mesh.indices[f + k]];
        for (int k = 0; k < 3; ++k) edges[f + k] = edgeKey(wtris[f + k], wtris[f + (k + 1) % 3]);
      }
    });
    detail::parallelSort(edges.begin(), edges.end(), te);
    // Runs of equal keys, counted per range; a range starts at the first run that begins in it.
    std::vector<uint32_t> boundaryParts(te, 0), nonManifoldParts(te, 0);
    detail::parallelRanges(edges.size(), te, [&](unsigned t, size_t b, size_t e) {
      size_t i = b;
      while (i > 0 && i < e && edges[i] == edges[i - 1]) ++i;  // the run began in an earlier range
      while (i < e) {
        size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        boundaryParts[t] += (j - i) == 1;
        nonManifoldParts[t] += (j - i) > 2;
        i = j;
      }
    });
    uint32_t boundary = 0, nonManifold = 0;
    for (unsigned t = 0; t < te; ++t) {
      boundary += boundaryParts[t];
      nonManifold += nonManifoldParts[t];
    }
    rep.boundaryEdges = boundary;
    rep.nonManifoldEdges = nonManifold;
    // One corner index of the welded faces serves the fan count and the normals.
    const CornerIndex around = cornerIndex(wtris, n, options.threads);
    rep.nonManifoldVertices = countNonManifoldVertices(wtris, around, options.threads);
    if (boundary)
      addWarning(rep, plural(boundary, "boundary edge", "boundary edges") +
                          " (open mesh): one-sided curvature estimates there");
    if (nonManifold)
      addWarning(rep, plural(nonManifold, "non-manifold edge", "non-manifold edges") +
                          " (more than two faces): kept");
    if (rep.nonManifoldVertices)
      addWarning(rep, plural(rep.nonManifoldVertices, "non-manifold vertex", "non-manifold vertices") +
                          " (several fans): kept");

    std::vector<uint8_t> referenced(n, 0);
    for (uint32_t w : wtris) referenced[w] = 1;
    uint32_t unreferenced = 0;
    for (size_t v = 0; v < n; ++v) unreferenced += !referenced[mesh.weldedIndex[v]];
    rep.unreferencedVertices = unreferenced;
    if (unreferenced)
      addWarning(rep, plural(unreferenced, "vertex is", "vertices are") +
                          " used by no face: zero curvature");

    // Normals: computed on the welded topology when missing, per vertex when broken.
    std::vector<glm::dvec3> wpos(n);
    for (size_t v = 0; v < n; ++v) wpos[v] = glm::dvec3(mesh.positions[v]);
    std::vector<uint8_t> valid;
    std::vector<glm::dvec3> computed = angleWeightedNormals(wpos, wtris, around, &valid, options.threads);
    if (mesh.normals.size() != n) {
      if (!mesh.normals.empty())
        addWarning(rep, "normal count does not match the vertex count: normals recomputed");
      mesh.normals.resize(n);
      for (size_t v = 0; v < n; ++v) mesh.normals[v] = glm::vec3(computed[mesh.weldedIndex[v]]);
      rep.computedNormals = 1;
    } else {
      uint32_t repaired = 0;
      for (size_t v = 0; v < n; ++v) {
        glm::vec3& nv = mesh.normals[v];
        float len = glm::length(nv);
        if (!finite(nv) || !(len > 1e-20f) || !std::isfinite(len)) {
          nv = glm::vec3(computed[mesh.weldedIndex[v]]);
          ++repaired;
        } else {
          nv /= len;
        }
      }
      if (repaired) {
        rep.repairedNormals += repaired;
        addWarning(rep, plural(repaired, "supplied normal was", "supplied normals were") +
                            " zero or NaN: recomputed");
      }
    }
    return {};
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while repairing the mesh");
  }
}

Result<WeldedMesh> buildWeldedMesh(const Mesh& mesh, unsigned threads) {
  try {
    const size_t n = mesh.positions.size();
    if (mesh.weldedIndex.size() != n || mesh.normals.size() != n)
      return makeError(ErrorCode::InvalidArgument, "buildWeldedMesh needs a mesh that repairMesh accepted");
    WeldedMesh w;
    w.vertexOf.assign(n, UINT32_MAX);
    for (size_t v = 0; v < n; ++v) {
      uint32_t r = mesh.weldedIndex[v];
      if (r >= n || mesh.weldedIndex[r] != r)
        return makeError(ErrorCode::InvalidArgument, "weldedIndex is not a map to representatives");
      if (w.vertexOf[r] == UINT32_MAX) {
        w.vertexOf[r] = uint32_t(w.representative.size());
        w.representative.push_back(r);
      }
      w.vertexOf[v] = w.vertexOf[r];
    }
    const size_t m = w.representative.size();
    w.positions.resize(m);
    w.normals.assign(m, glm::dvec3(0.0));
    for (size_t i = 0; i < m; ++i) w.positions[i] = glm::dvec3(mesh.positions[w.representative[i]]);
    for (size_t v = 0; v < n; ++v) w.normals[w.vertexOf[v]] += glm::dvec3(mesh.normals[v]);
    for (size_t i = 0; i < m; ++i) {
      double len = glm::length(w.normals[i]);
      // Copies with opposite normals cancel: fall back to the representative's own.
      w.normals[i] = len > 1e-12 ? w.normals[i] / len : glm::dvec3(mesh.normals[w.representative[i]]);
    }
    w.triangles.resize(mesh.indices.size());
    for (size_t i = 0; i < mesh.indices.size(); ++i) {
      if (mesh.indices[i] >= n) return makeError(ErrorCode::InvalidArgument, "index out of range");
      w.triangles[i] = w.vertexOf[mesh.indices[i]];
    }
    // Corner CSR, ascending corner order per vertex (a counting sort keeps it).
    CornerIndex around = cornerIndex(w.triangles, m, threads);
    w.cornerOffsets = std::move(around.offsets);
    w.corners = std::move(around.corners);
    // Vertex adjacency from the corners: each range of vertices lists its neighbours on its
    // own, then the lists are laid end to end.
    const unsigned tn = detail::resolveThreadCount(threads, m, 4096);
    std::vector<std::vector<uint32_t>> lists(tn);
    w.neighbourOffsets.assign(m + 1, 0);
    detail::parallelRanges(m, tn, [&](unsigned t, size_t b, size_t e) {
      std::vector<uint32_t> nb;
      for (size_t i = b; i < e; ++i) {
        nb.clear();
        for (uint32_t k = w.cornerOffsets[i]; k < w.cornerOffsets[i + 1]; ++k) {
          uint32_t c = w.corners[k], f = c / 3 * 3, j = c % 3;
          nb.push_back(w.triangles[f + (j + 1) % 3]);
          nb.push_back(w.triangles[f + (j + 2) % 3]);
        }
        std::sort(nb.begin(), nb.end());
        nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
        lists[t].insert(lists[t].end(), nb.begin(), nb.end());
        w.neighbourOffsets[i + 1] = uint32_t(nb.size());
      }
    });
    for (size_t i = 0; i < m; ++i) w.neighbourOffsets[i + 1] += w.neighbourOffsets[i];
    w.neighbours.resize(w.neighbourOffsets[m]);
    detail::parallelRanges(m, tn, [&](unsigned t, size_t b, size_t) {
      std::copy(lists[t].begin(), lists[t].end(), w.neighbours.begin() + w.neighbourOffsets[b]);
    });
    return w;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while building the welded mesh");
  }
}

double medianWeldedEdgeLength(const WeldedMesh& w, unsigned threads) {
  // The unique edges are the neighbour pairs (i, j > i): their lengths, per range of vertices,
  // then the lower median by selection (the same element a sort would give).
  const size_t m = w.vertexCount();
  const unsigned tn = detail::resolveThreadCount(threads, m, 4096);
  std::vector<std::vector<double>> parts(tn);
  detail::parallelRanges(m, tn, [&](unsigned t, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      for (uint32_t k = w.neighbourOffsets[i]; k < w.neighbourOffsets[i + 1]; ++k)
        if (w.neighbours[k] > i) parts[t].push_back(glm::length(w.positions[i] - w.positions[w.neighbours[k]]));
  });
  std::vector<double> lengths;
  for (const auto& p : parts) lengths.insert(lengths.end(), p.begin(), p.end());
  if (lengths.empty()) return 0.0;
  const size_t mid = (lengths.size() - 1) / 2;
  std::nth_element(lengths.begin(), lengths.begin() + mid, lengths.end());
  return lengths[mid];
}

} // namespace ar
