#include "engine/mesh/mesh_repair.hpp"

#include "engine/mesh/parallel.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <new>
#include <span>

namespace ar {

namespace {

bool finite(const glm::vec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

struct TriKey {  // a face's welded corners, sorted
  uint32_t v[3];
};

std::string plural(uint32_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The corners (3·face + k) of each vertex of a triangle list, ascending (a counting sort
// keeps the order): vertex v's are corners[offsets[v] .. offsets[v + 1]).
struct CornerIndex {
  detail::ScratchVector<uint32_t> offsets, corners;
};

CornerIndex cornerIndex(std::span<const uint32_t> tris, size_t vertexCount, unsigned threads) {
  CornerIndex ci;
  ci.offsets.resize(vertexCount + 1);  // every entry set by the prefix sum below
  ci.corners.resize(tris.size());
  // One histogram of vertexCount counts per thread: about as many threads as there are
  // corners per vertex at most (≈ 6 on a closed mesh, 2 for repairMesh's face groups), so
  // that they take about what `corners` takes. Rounded to the nearest: the face groups of a
  // closed mesh have 1.99… entries per vertex, which rounded down ran them on one thread.
  const size_t perVertex = (tris.size() + std::max<size_t>(vertexCount, 1) / 2) / std::max<size_t>(vertexCount, 1);
  const unsigned tn = std::min(detail::resolveThreadCount(threads, tris.size(), 4096),
                               static_cast<unsigned>(std::max<size_t>(1, perVertex)));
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
  // The scatter below first-touches `corners` at random, its faults landing unevenly on the
  // threads (17 against 181 ms for the two halves at 2.2M vertices); touched in order first,
  // in chunks, the faults spread evenly and the scatter finds its pages.
  detail::parallelFor(tris.size(), tn, [&](size_t b, size_t e) { std::fill(ci.corners.begin() + b, ci.corners.begin() + e, 0u); });
  detail::parallelRanges(tris.size(), tn, [&](unsigned t, size_t b, size_t e) {
    std::vector<uint32_t>& fill = count[t];
    for (size_t c = b; c < e; ++c) ci.corners[fill[tris[c]]++] = uint32_t(c);
  });
  return ci;
}

// The welded topology's defects, counted around each vertex on its own (`around`:
// cornerIndex(tris)): vertices whose incident faces split into more than one edge-connected
// fan (a "bow tie", union-find over the faces around the vertex), and the edges (v, x > v)
// used by one face (boundary) or by more than two (non-manifold), found among v's faces, so
// that no global sort of the edges is needed. Faces repeat no vertex (the face filter).
struct TopologyCounts {
  uint32_t nonManifoldVertices = 0, boundaryEdges = 0, nonManifoldEdges = 0;
};

TopologyCounts countTopologyDefects(std::span<const uint32_t> tris, const CornerIndex& around, unsigned threads) {
  const size_t vertexCount = around.offsets.size() - 1;
  // Each vertex on its own: counts per thread, summed.
  const unsigned tn = detail::resolveThreadCount(threads, vertexCount, 4096);
  std::vector<TopologyCounts> counts(tn);
  detail::parallelChunks(vertexCount, tn, [&](unsigned t, size_t, size_t vb, size_t ve) {
    std::vector<uint32_t> parent;
    std::vector<std::pair<uint32_t, uint32_t>> others;
    TopologyCounts c;
    for (size_t v = vb; v < ve; ++v) {
      const uint32_t b = around.offsets[v], e = around.offsets[v + 1];
      if (e == b) continue;
      // The other corners (x, face) of v's faces, sorted: a run of one x is the edge (v, x)
      // with its faces. Valences are small, so a sorted list beats a hash map here.
      others.clear();
      for (uint32_t i = b; i < e; ++i) {
        const uint32_t f = around.corners[i] / 3;
        for (int k = 0; k < 3; ++k) {
          const uint32_t x = tris[3 * f + k];
          if (x != v) others.emplace_back(x, i - b);
        }
      }
      std::sort(others.begin(), others.end());
      for (size_t i = 0; i < others.size();) {
        size_t j = i + 1;
        while (j < others.size() && others[j].first == others[i].first) ++j;
        if (others[i].first > v) {  // each edge once, at its lower vertex
          c.boundaryEdges += (j - i) == 1;
          c.nonManifoldEdges += (j - i) > 2;
        }
        i = j;
      }
      if (e - b < 2) continue;
      // Two faces around v are in the same fan when they share an edge (v, x).
      parent.resize(e - b);
      for (uint32_t i = 0; i < e - b; ++i) parent[i] = i;
      auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      for (size_t i = 1; i < others.size(); ++i)
        if (others[i].first == others[i - 1].first) parent[find(others[i].second)] = find(others[i - 1].second);
      uint32_t roots = 0;
      for (uint32_t i = 0; i < e - b; ++i) roots += find(i) == i;
      c.nonManifoldVertices += roots > 1;
    }
    counts[t].nonManifoldVertices += c.nonManifoldVertices;  // a thread takes several chunks
    counts[t].boundaryEdges += c.boundaryEdges;
    counts[t].nonManifoldEdges += c.nonManifoldEdges;
  });
  TopologyCounts total;
  for (const TopologyCounts& c : counts) {
    total.nonManifoldVertices += c.nonManifoldVertices;
    total.boundaryEdges += c.boundaryEdges;
    total.nonManifoldEdges += c.nonManifoldEdges;
  }
  return total;
}

// `position(i)`: vertex i's position in double (repairMesh reads its float positions through
// it, exactly, without a 24-byte-per-vertex copy).
template <typename Position>
detail::ScratchVector<glm::dvec3> angleWeightedNormals(size_t nv, Position&& position, std::span<const uint32_t> triangles,
                                                      const CornerIndex& around, std::vector<uint8_t>* valid, unsigned threads) {
  const size_t nf = triangles.size() / 3;
  const unsigned tn = detail::resolveThreadCount(threads, std::max(nv, nf), 4096);
  // The corner angle from the edge vectors: atan2(|a × b|, a · b) stays accurate near 0 and π.
  auto angle = [](const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
  };
  // Each vertex gathers its corners in ascending face order: the order (and so the sums, to
  // the bit) of a face-order scatter, independent of the thread count. The unit face normal
  // (none for a face without one: it contributes nothing) is computed at each of its corners
  // from the edges the angle needs anyway: three times the arithmetic of a per-face array,
  // but no 24 bytes per face written and gathered back.
  detail::ScratchVector<glm::dvec3> sum(nv);  // every entry set below
  if (valid) valid->assign(nv, 1);
  detail::parallelFor(nv, tn, [&](size_t b, size_t e) {
    for (size_t v = b; v < e; ++v) {
      glm::dvec3 s(0.0);
      for (uint32_t k = around.offsets[v]; k < around.offsets[v + 1]; ++k) {
        const uint32_t c = around.corners[k], f = c / 3;
        if (f >= nf) continue;  // a trailing partial face (a list not of triples) has no normal
        const uint32_t a = triangles[3 * f], bb = triangles[3 * f + 1], cc = triangles[3 * f + 2];
        const glm::dvec3 pa = position(a), pb = position(bb), pc = position(cc);
        const glm::dvec3 ab = pb - pa, ac = pc - pa, bc = pc - pb;
        const glm::dvec3 fn = glm::cross(ab, ac);
        const double len = glm::length(fn);
        if (!(len > 0.0) || !std::isfinite(len)) continue;
        const int corner = int(c % 3);
        const double w = corner == 0 ? angle(ab, ac) : corner == 1 ? angle(bc, -ab) : angle(-ac, -bc);
        s += w * (fn / len);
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

void addWarning(MeshReport& report, const std::string& line) {
  if (std::find(report.warnings.begin(), report.warnings.end(), line) == report.warnings.end())
    report.warnings.push_back(line);
}

std::vector<uint32_t> weldPositions(const std::vector<glm::vec3>& positions, double tolerance,
                                    const std::vector<uint8_t>& eligible, unsigned threads) {
  const size_t n = positions.size();
  std::vector<uint32_t> rep(n);
  const unsigned tn = detail::resolveThreadCount(threads, n, 4096);
  detail::parallelFor(n, tn, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) rep[i] = uint32_t(i);
  });
  auto ok = [&](size_t i) { return (eligible.empty() || eligible[i]) && finite(positions[i]); };

  // The box of the eligible vertices, per range, then combined.
  std::vector<glm::dvec3> los(tn, glm::dvec3(std::numeric_limits<double>::max())),
      his(tn, glm::dvec3(-std::numeric_limits<double>::max()));
  std::vector<uint8_t> anys(tn, 0);
  detail::parallelRanges(n, tn, [&](unsigned t, size_t b, size_t e) {
    glm::dvec3 l = los[t], h = his[t];  // locals: the per-thread slots share a cache line
    bool seen = false;
    for (size_t i = b; i < e; ++i)
      if (ok(i)) {
        l = glm::min(l, glm::dvec3(positions[i]));
        h = glm::max(h, glm::dvec3(positions[i]));
        seen = true;
      }
    los[t] = l;
    his[t] = h;
    anys[t] = seen;
  });
  glm::dvec3 lo = los[0], hi = his[0];
  bool any = false;
  for (unsigned t = 0; t < tn; ++t) {
    lo = glm::min(lo, los[t]);
    hi = glm::max(hi, his[t]);
    any = any || anys[t];
  }
  if (!any) return rep;
  // Cells 4 to 32 tolerances wide: a partner can only lie in a neighbouring cell along an
  // axis where the vertex is within one tolerance of the cell's face, so at 32 about one
  // vertex in six looks beyond its own cell (at 4, seven in eight: a random probe of the run
  // table per neighbour cell was most of the weld's time on large meshes). Wider than a
  // quarter of a surface's typical vertex spacing (extent / √n) they would gather many
  // vertices each, so not wider than that (a large tolerance keeps 4). Widened when the box
  // would need more than 2^20 cells per axis. The cell size does not change the result.
  double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const double spacing = extent / std::sqrt(double(n));
  double cell = std::max({4.0 * tolerance, std::min(32.0 * tolerance, 0.25 * spacing), extent / double(1 << 20), 1e-300});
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
  //
  // Which cells a vertex must search, per vertex: bit 2a (2a + 1) when it lies within one
  // tolerance of its cell's lower (upper) face along axis a, kEarlierInCell when an earlier
  // vertex shares its cell (set with the run table below); a vertex with neither has no
  // partner and is skipped without touching the table.
  constexpr uint8_t kEarlierInCell = 1u << 6;
  auto facesNear = [&](const glm::dvec3& q, const glm::ivec3& c) {
    uint8_t faces = 0;
    for (int a = 0; a < 3; ++a) {
      const double frac = q[a] - double(c[a]);
      if (frac < edge) faces |= uint8_t(1u << (2 * a));
      if (frac > 1.0 - edge) faces |= uint8_t(1u << (2 * a + 1));
    }
    return faces;
  };
  detail::ScratchVector<uint64_t> keyOf(n);
  detail::ScratchVector<uint8_t> search(n);
  detail::parallelFor(n, tn, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      if (!ok(i)) {
        keyOf[i] = UINT64_MAX;
        search[i] = 0;
        continue;
      }
      const glm::dvec3 q = scaled(positions[i]);
      const glm::ivec3 c = cellOf(q);
      keyOf[i] = key(c);
      search[i] = facesNear(q, c);
    }
  });
  struct CellEntry {  // trivial: filled by the compaction, not zeroed first
    uint64_t key;
    uint32_t index;
    bool operator<(const CellEntry& o) const { return key != o.key ? key < o.key : index < o.index; }
  };
  detail::ScratchVector<CellEntry> cells(n);
  cells.resize(detail::parallelCompact(
      n, tn, [&](size_t i) { return keyOf[i] != UINT64_MAX; },
      [&](size_t i, size_t slot) { cells[slot] = {keyOf[i], uint32_t(i)}; }));
  detail::parallelSort(cells.begin(), cells.end(), tn);  // (key, index): no ties
  // Each occupied cell's run in `cells`, found through an open-addressing table (built once,
  // read by every thread): a lookup costs a probe or two instead of a binary search. A slot
  // holds where its run begins (4 bytes; the key is the run's first entry's, the run ends
  // where the key changes): the table is a quarter of what keys and bounds in it would be,
  // and it is written fresh, page faults and all, by every call.
  constexpr uint32_t kEmpty = UINT32_MAX;
  size_t slots = 16;
  while (slots < 2 * cells.size()) slots *= 2;
  detail::ScratchVector<uint32_t> table(slots);
  detail::parallelFor(slots, tn, [&](size_t b, size_t e) { std::fill(table.begin() + b, table.begin() + e, kEmpty); });
  auto slotOf = [&](uint64_t k) { return size_t((k * 0x9E3779B97F4A7C15ull) >> 17) & (slots - 1); };
  // Filled in parallel: each chunk inserts the runs that begin in it (a run may end past the
  // chunk), claiming a free slot with a compare-and-swap; keys are unique, so the table holds
  // the same runs whatever the thread count (only their slots may differ).
  detail::parallelChunks(cells.size(), tn, [&](unsigned, size_t, size_t rb, size_t re) {
    size_t b = rb;
    while (b > 0 && b < re && cells[b].key == cells[b - 1].key) ++b;  // began in an earlier chunk
    while (b < re) {
      size_t e = b + 1;
      for (; e < cells.size() && cells[e].key == cells[b].key; ++e) search[cells[e].index] |= kEarlierInCell;
      for (size_t h = slotOf(cells[b].key);; h = (h + 1) & (slots - 1)) {
        uint32_t expected = kEmpty;
        if (std::atomic_ref<uint32_t>(table[h]).compare_exchange_strong(expected, uint32_t(b), std::memory_order_relaxed))
          break;
      }
      b = e;
    }
  });
  // The first entry of cell k's run, or cells.size() when no vertex lies in it.
  auto runOf = [&](uint64_t k) -> size_t {
    for (size_t h = slotOf(k);; h = (h + 1) & (slots - 1)) {
      if (table[h] == kEmpty) return cells.size();
      if (cells[table[h]].key == k) return table[h];
    }
  };
  // (i, j < i) per chunk of vertices: chunks in index order, each in index order.
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> partners(detail::chunkPlan(n, tn).count());
  detail::parallelChunks(n, tn, [&](unsigned, size_t k, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const uint8_t where = search[i];
      if (!where) continue;  // not eligible, or alone in its cell and far from its faces
      const glm::ivec3 c = cellOf(scaled(positions[i]));
      glm::ivec3 from, to;
      for (int a = 0; a < 3; ++a) {
        from[a] = where & (1u << (2 * a)) ? -1 : 0;
        to[a] = where & (1u << (2 * a + 1)) ? 1 : 0;
      }
      for (int dz = from.z; dz <= to.z; ++dz)
        for (int dy = from.y; dy <= to.y; ++dy)
          for (int dx = from.x; dx <= to.x; ++dx) {
            if (dx == 0 && dy == 0 && dz == 0 && !(where & kEarlierInCell)) continue;  // first in its cell
            const uint64_t cellKey = key(c + glm::ivec3(dx, dy, dz));
            for (size_t r = runOf(cellKey); r < cells.size() && cells[r].key == cellKey && cells[r].index < i; ++r) {
              const uint32_t j = cells[r].index;
              glm::dvec3 d = glm::dvec3(positions[j]) - glm::dvec3(positions[i]);
              if (glm::dot(d, d) <= tol2) partners[k].emplace_back(uint32_t(i), j);
            }
          }
    }
  });
  for (const auto& part : partners)  // chunks in index order, each in index order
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

detail::ScratchVector<glm::dvec3> angleWeightedNormals(std::span<const glm::dvec3> positions,
                                                      std::span<const uint32_t> triangles,
                                                      std::vector<uint8_t>* valid, unsigned threads) {
  return angleWeightedNormals(
      positions.size(), [&](uint32_t i) { return positions[i]; }, triangles,
      cornerIndex(triangles, positions.size(), threads), valid, threads);
}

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
    // Per range, then combined in range order: glm::min and glm::max keep the earlier of equal
    // values (+0 or −0), so the box is the sequential loop's, bit for bit.
    std::vector<uint8_t> finiteVertex(n);
    const unsigned tb = detail::resolveThreadCount(options.threads, n, 65536);
    std::vector<glm::vec3> los(tb, glm::vec3(std::numeric_limits<float>::max())),
        his(tb, glm::vec3(-std::numeric_limits<float>::max()));
    std::vector<uint32_t> nonFiniteParts(tb, 0);
    detail::parallelRanges(n, tb, [&](unsigned t, size_t b, size_t e) {
      glm::vec3 l = los[t], h = his[t];  // locals: the per-thread slots share a cache line
      uint32_t bad = 0;
      for (size_t v = b; v < e; ++v) {
        finiteVertex[v] = finite(mesh.positions[v]);
        if (!finiteVertex[v]) {
          ++bad;
        } else {
          l = glm::min(l, mesh.positions[v]);
          h = glm::max(h, mesh.positions[v]);
        }
      }
      los[t] = l;
      his[t] = h;
      nonFiniteParts[t] = bad;
    });
    glm::vec3 lo = los[0], hi = his[0];
    uint32_t nonFinite = 0;
    for (unsigned t = 0; t < tb; ++t) {
      lo = glm::min(lo, los[t]);
      hi = glm::max(hi, his[t]);
      nonFinite += nonFiniteParts[t];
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
    const size_t inputFaces = mesh.indices.size() / 3;
    const unsigned tf = detail::resolveThreadCount(options.threads, inputFaces, 4096);
    detail::ScratchVector<uint32_t> kept(mesh.indices.size());
    const size_t keptFaces = detail::parallelCompact(
        inputFaces, tf,
        [&](size_t f) {
          const uint32_t* t = &mesh.indices[3 * f];
          bool good = true;
          for (int k = 0; k < 3; ++k) good = good && t[k] < n && finiteVertex[t[k]];
          return good;
        },
        [&](size_t f, size_t slot) { std::copy_n(&mesh.indices[3 * f], 3, &kept[3 * slot]); });
    kept.resize(3 * keptFaces);
    const uint32_t invalid = uint32_t(inputFaces - keptFaces);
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

    // Degenerate (zero-area after welding) and duplicate faces. Every face's sorted welded
    // corners (its key; degenerate faces get none), then the faces grouped by their lowest
    // welded corner (a counting sort, input order kept within a group): duplicates share a
    // group, and within each the first face (in input order) of every key is kept.
    const double minCross = 1e-12 * diag * diag;
    const size_t faceCount = kept.size() / 3;
    constexpr uint32_t kDegenerate = UINT32_MAX;
    detail::ScratchVector<TriKey> keys(faceCount);
    detail::parallelFor(faceCount, tf, [&](size_t fb, size_t fe) {
      for (size_t face = fb; face < fe; ++face) {
        const size_t f = 3 * face;
        uint32_t w[3] = {mesh.weldedIndex[kept[f]], mesh.weldedIndex[kept[f + 1]], mesh.weldedIndex[kept[f + 2]]};
        glm::dvec3 a(mesh.positions[w[0]]), b(mesh.positions[w[1]]), c(mesh.positions[w[2]]);
        double cross = glm::length(glm::cross(b - a, c - a));
        TriKey& key = keys[face];
        if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || !(cross > minCross)) {
          key.v[0] = key.v[1] = key.v[2] = kDegenerate;
          continue;
        }
        key = TriKey{{w[0], w[1], w[2]}};
        std::sort(key.v, key.v + 3);
      }
    });
    detail::ScratchVector<uint32_t> lowest(faceCount);
    detail::parallelFor(faceCount, tf, [&](size_t b, size_t e) {
      for (size_t f = b; f < e; ++f) lowest[f] = keys[f].v[0] == kDegenerate ? uint32_t(n) : keys[f].v[0];
    });
    // Group n holds the degenerate faces.
    const CornerIndex groups = cornerIndex(lowest, n + 1, options.threads);
    std::vector<uint8_t> drop(faceCount, 0);
    const unsigned tg = detail::resolveThreadCount(options.threads, n, 4096);
    const uint32_t duplicate = uint32_t(detail::parallelCount(n, tg, [&](size_t vb, size_t ve) {
      std::vector<std::pair<uint64_t, uint32_t>> group;  // ((v1, v2), face)
      size_t found = 0;
      for (size_t v = vb; v < ve; ++v) {
        const uint32_t b = groups.offsets[v], e = groups.offsets[v + 1];
        if (e - b < 2) continue;
        group.clear();
        for (uint32_t i = b; i < e; ++i) {
          const uint32_t face = groups.corners[i];
          group.emplace_back((uint64_t(keys[face].v[1]) << 32) | keys[face].v[2], face);
        }
        std::sort(group.begin(), group.end());
        for (size_t i = 1; i < group.size(); ++i)
          if (group[i].first == group[i - 1].first) {
            drop[group[i].second] = 1;
            ++found;
          }
      }
      return found;
    }));
    const uint32_t degenerate = groups.offsets[n + 1] - groups.offsets[n];
    // The kept faces, compacted from `kept` straight into the mesh's index list (at most as
    // long; untouched when no face is left, the error below).
    const size_t cleanFaces = detail::parallelCompact(
        faceCount, tf, [&](size_t f) { return keys[f].v[0] != kDegenerate && !drop[f]; },
        [&](size_t f, size_t slot) { std::copy_n(&kept[3 * f], 3, &mesh.indices[3 * slot]); });
    if (degenerate) {
      rep.droppedDegenerateFaces += degenerate;
      addWarning(rep, plural(degenerate, "zero-area face", "zero-area faces") + " dropped");
    }
    if (duplicate) {
      rep.droppedDuplicateFaces += duplicate;
      addWarning(rep, plural(duplicate, "duplicate face", "duplicate faces") + " dropped");
    }
    if (cleanFaces == 0)
      return makeError(ErrorCode::InvalidMesh,
                       "mesh '" + mesh.name + "' has no usable face (all " +
                           std::to_string(mesh.indices.size() / 3) +
                           " are degenerate, duplicate or invalid)");
    mesh.indices.resize(3 * cleanFaces);

    // Topology on the welded faces; one corner index serves the counts and the normals.
    const unsigned te = detail::resolveThreadCount(options.threads, mesh.indices.size() / 3, 4096);
    detail::ScratchVector<uint32_t> wtris(mesh.indices.size());
    detail::parallelFor(wtris.size(), te, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) wtris[i] = mesh.weldedIndex[mesh.indices[i]];
    });
    const CornerIndex around = cornerIndex(wtris, n, options.threads);
    const TopologyCounts topology = countTopologyDefects(wtris, around, options.threads);
    const uint32_t boundary = topology.boundaryEdges, nonManifold = topology.nonManifoldEdges;
    rep.boundaryEdges = boundary;
    rep.nonManifoldEdges = nonManifold;
    rep.nonManifoldVertices = topology.nonManifoldVertices;
    if (boundary)
      addWarning(rep, plural(boundary, "boundary edge", "boundary edges") +
                          " (open mesh): one-sided curvature estimates there");
    if (nonManifold)
      addWarning(rep, plural(nonManifold, "non-manifold edge", "non-manifold edges") +
                          " (more than two faces): kept");
    if (rep.nonManifoldVertices)
      addWarning(rep, plural(rep.nonManifoldVertices, "non-manifold vertex", "non-manifold vertices") +
                          " (several fans): kept");

    // A welded vertex is used when some face has a corner at it (`around` indexes them).
    const unsigned tv = detail::resolveThreadCount(options.threads, n, 4096);
    const uint32_t unreferenced = uint32_t(detail::parallelCount(n, tv, [&](size_t b, size_t e) {
      size_t c = 0;
      for (size_t v = b; v < e; ++v) {
        const uint32_t w = mesh.weldedIndex[v];
        c += around.offsets[w + 1] == around.offsets[w];
      }
      return c;
    }));
    rep.unreferencedVertices = unreferenced;
    if (unreferenced)
      addWarning(rep, plural(unreferenced, "vertex is", "vertices are") +
                          " used by no face: zero curvature");

    // Normals: computed on the welded topology when missing, per vertex when broken.
    std::vector<uint8_t> valid;
    const detail::ScratchVector<glm::dvec3> computed = angleWeightedNormals(
        n, [&](uint32_t i) { return glm::dvec3(mesh.positions[i]); }, wtris, around, &valid, options.threads);
    if (mesh.normals.size() != n) {
      if (!mesh.normals.empty())
        addWarning(rep, "normal count does not match the vertex count: normals recomputed");
      mesh.normals.resize(n);
      detail::parallelFor(n, tv, [&](size_t b, size_t e) {
        for (size_t v = b; v < e; ++v) mesh.normals[v] = glm::vec3(computed[mesh.weldedIndex[v]]);
      });
      rep.computedNormals = 1;
    } else {
      const uint32_t repaired = uint32_t(detail::parallelCount(n, tv, [&](size_t b, size_t e) {
        size_t c = 0;
        for (size_t v = b; v < e; ++v) {
          glm::vec3& nv = mesh.normals[v];
          float len = glm::length(nv);
          if (!finite(nv) || !(len > 1e-20f) || !std::isfinite(len)) {
            nv = glm::vec3(computed[mesh.weldedIndex[v]]);
            ++c;
          } else {
            nv /= len;
          }
        }
        return c;
      }));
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
    // Welded vertices are numbered in the order their representatives first appear. repairMesh
    // merges copies into earlier vertices, so each representative appears at its own index
    // first: then a count per range numbers them in parallel and each welded normal sums its
    // copies' in vertex order (the representative's first; copies are few and are added one
    // after another). Any other map to representatives takes the sequential loop.
    const unsigned tn = detail::resolveThreadCount(threads, n, 4096);
    std::vector<uint32_t> firstOf(tn + 1, 0);
    std::vector<uint8_t> bad(tn, 0), later(tn, 0);
    detail::parallelRanges(n, tn, [&](unsigned t, size_t b, size_t e) {
      uint32_t c = 0;
      for (size_t v = b; v < e; ++v) {
        const uint32_t r = mesh.weldedIndex[v];
        if (r >= n || mesh.weldedIndex[r] != r) bad[t] = 1;
        else later[t] |= r > v;
        c += r == v;
      }
      firstOf[t + 1] = c;
    });
    bool ordered = true;
    for (unsigned t = 0; t < tn; ++t) {
      if (bad[t]) return makeError(ErrorCode::InvalidArgument, "weldedIndex is not a map to representatives");
      ordered = ordered && !later[t];
      firstOf[t + 1] += firstOf[t];
    }
    const size_t m = firstOf[tn];
    w.vertexOf.resize(n);
    w.representative.resize(m);
    w.positions.resize(m);
    w.normals.resize(m);
    const unsigned tm = detail::resolveThreadCount(threads, m, 4096);
    if (ordered) {
      detail::parallelRanges(n, tn, [&](unsigned t, size_t b, size_t e) {
        uint32_t next = firstOf[t];
        for (size_t v = b; v < e; ++v)
          if (mesh.weldedIndex[v] == v) {
            w.vertexOf[v] = next;
            w.representative[next++] = uint32_t(v);
          }
      });
      std::vector<uint32_t> copies;  // ascending
      for (size_t v = 0; v < n; ++v)
        if (mesh.weldedIndex[v] != v) copies.push_back(uint32_t(v));
      for (uint32_t v : copies) w.vertexOf[v] = w.vertexOf[mesh.weldedIndex[v]];
      detail::parallelFor(m, tm, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) w.normals[i] = glm::dvec3(mesh.normals[w.representative[i]]);
      });
      for (uint32_t v : copies) w.normals[w.vertexOf[v]] += glm::dvec3(mesh.normals[v]);
    } else {
      std::fill(w.vertexOf.begin(), w.vertexOf.end(), UINT32_MAX);
      std::fill(w.normals.begin(), w.normals.end(), glm::dvec3(0.0));
      uint32_t next = 0;
      for (size_t v = 0; v < n; ++v) {
        const uint32_t r = mesh.weldedIndex[v];
        if (w.vertexOf[r] == UINT32_MAX) {
          w.vertexOf[r] = next;
          w.representative[next++] = r;
        }
        w.vertexOf[v] = w.vertexOf[r];
        w.normals[w.vertexOf[v]] += glm::dvec3(mesh.normals[v]);
      }
    }
    detail::parallelFor(m, tm, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        w.positions[i] = glm::dvec3(mesh.positions[w.representative[i]]);
        double len = glm::length(w.normals[i]);
        // Copies with opposite normals cancel: fall back to the representative's own.
        w.normals[i] = len > 1e-12 ? w.normals[i] / len : glm::dvec3(mesh.normals[w.representative[i]]);
      }
    });
    w.triangles.resize(mesh.indices.size());
    std::vector<uint8_t> outOfRange(tn, 0);
    detail::parallelRanges(mesh.indices.size(), tn, [&](unsigned t, size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        if (mesh.indices[i] >= n) {
          outOfRange[t] = 1;
          break;
        }
        w.triangles[i] = w.vertexOf[mesh.indices[i]];
      }
    });
    for (uint8_t o : outOfRange)
      if (o) return makeError(ErrorCode::InvalidArgument, "index out of range");
    // Corner CSR, ascending corner order per vertex (a counting sort keeps it).
    CornerIndex around = cornerIndex(w.triangles, m, threads);
    w.cornerOffsets = std::move(around.offsets);
    w.corners = std::move(around.corners);
    // Vertex adjacency from the corners: each chunk of vertices lists its neighbours on its
    // own, then the lists are laid end to end. A list reserves its chunk's bound (two per
    // corner) so that it never grows by copying: untouched capacity costs no page, a copy
    // faults every page twice (one chunk for one thread: the whole 53 MB list at 2.2M vertices).
    const detail::ChunkPlan listChunks = detail::chunkPlan(m, tm);
    std::vector<detail::ScratchVector<uint32_t>> lists(listChunks.count());  // per chunk of vertices
    w.neighbourOffsets.resize(m + 1);
    w.neighbourOffsets[0] = 0;
    detail::parallelChunks(m, tm, [&](unsigned, size_t chunk, size_t b, size_t e) {
      lists[chunk].reserve(2 * size_t(w.cornerOffsets[e] - w.cornerOffsets[b]));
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
        lists[chunk].insert(lists[chunk].end(), nb.begin(), nb.end());
        w.neighbourOffsets[i + 1] = uint32_t(nb.size());
      }
    });
    for (size_t i = 0; i < m; ++i) w.neighbourOffsets[i + 1] += w.neighbourOffsets[i];
    if (lists.size() == 1) {
      w.neighbours = std::move(lists[0]);  // already in place
    } else {
      w.neighbours.resize(w.neighbourOffsets[m]);
      detail::parallelFor(listChunks.count(), tm, [&](size_t kb, size_t ke) {
        for (size_t k = kb; k < ke; ++k)
          std::copy(lists[k].begin(), lists[k].end(), w.neighbours.begin() + w.neighbourOffsets[listChunks.begin(k)]);
      });
    }
    return w;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while building the welded mesh");
  }
}

double medianWeldedEdgeLength(const WeldedMesh& w, unsigned threads) {
  // The unique edges are the neighbour pairs (i, j > i) (each list ascending, so those j are
  // its tail): their lengths written per chunk of vertices at the chunk's offset, then the
  // lower median by selection (the same element a sort would give).
  const size_t m = w.vertexCount();
  const unsigned tn = detail::resolveThreadCount(threads, m, 4096);
  auto upperFirst = [&](size_t i) {
    const auto b = w.neighbours.begin() + w.neighbourOffsets[i], e = w.neighbours.begin() + w.neighbourOffsets[i + 1];
    return std::upper_bound(b, e, uint32_t(i));
  };
  const size_t chunks = detail::chunkPlan(m, tn).count();  // the same chunks in both passes
  std::vector<size_t> start(chunks + 1, 0);
  detail::parallelChunks(m, tn, [&](unsigned, size_t k, size_t b, size_t e) {
    size_t c = 0;
    for (size_t i = b; i < e; ++i) c += size_t(w.neighbours.begin() + w.neighbourOffsets[i + 1] - upperFirst(i));
    start[k + 1] = c;
  });
  for (size_t k = 0; k < chunks; ++k) start[k + 1] += start[k];
  if (start[chunks] == 0) return 0.0;
  detail::ScratchVector<double> lengths(start[chunks]);
  detail::parallelChunks(m, tn, [&](unsigned, size_t k, size_t b, size_t e) {
    size_t at = start[k];
    for (size_t i = b; i < e; ++i)
      for (auto it = upperFirst(i), end = w.neighbours.begin() + w.neighbourOffsets[i + 1]; it != end; ++it)
        lengths[at++] = glm::length(w.positions[i] - w.positions[*it]);
  });
  return detail::parallelSelectNonNegative(lengths, (lengths.size() - 1) / 2, tn);
}

} // namespace ar
