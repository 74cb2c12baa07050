#include "benchmarks/opencv_peer/opencv_peer.hpp"

#include <bit>
#include <cstdint>

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/imgproc.hpp>

namespace ar::peer {

namespace {
// v where c holds, else +0: a bit mask instead of a branch, so that GCC vectorizes the
// per-pixel loops (it does not if-convert float selects), and NaN in a dropped v never leaks.
inline float keepIf(bool c, float v) {
  return std::bit_cast<float>(std::bit_cast<uint32_t>(v) & (0u - static_cast<uint32_t>(c)));
}
inline float min1(float t) { return keepIf(t < 1.0f, t) + keepIf(!(t < 1.0f), 1.0f); }
} // namespace
namespace {

// The filters of one scale: (input plane, filtered slot, derivative along x, along y).
struct FilterSpec {
  int plane;
  bool dx, dy;
};
constexpr FilterSpec kFilters[7] = {
    {0, false, false},  // g ⊗ (m·k̂1)
    {1, false, false},  // g ⊗ (m·k̂2)
    {2, false, false},  // g ⊗ m
    {3, true, false},   // ∂x a1 = a1 ⊗ g'(x)g(y)
    {3, false, true},   // ∂y a1 = a1 ⊗ g(x)g'(y)
    {4, true, false},   // ∂x a2
    {4, false, true},   // ∂y a2
};

cv::Mat kernelRow(const std::vector<float>& taps, bool reverse) {
  cv::Mat k(1, static_cast<int>(taps.size()), CV_32F);
  for (size_t i = 0; i < taps.size(); ++i)
    k.at<float>(0, static_cast<int>(i)) = reverse ? taps[taps.size() - 1 - i] : taps[i];
  return k;
}

float smoothstepf(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// The per-pixel loops live in functions whose output rows are __restrict parameters (GCC
// honours restrict on parameters): with several input and output rows GCC 12 needs more
// runtime alias checks than it versions a loop for (vect-max-version-for-alias-checks = 10)
// and otherwise leaves the loop scalar, which made the tail of a scale cost as much as its
// seven filters. They are kept out of line (one call per row): inlined into the row loop,
// GCC 12 drops what the restrict parameters told it and tailRow is scalar again.

// Each per-pixel loop is also built for x86-64-v3 (AVX2, FMA), picked at load time where the CPU
// has it (GCC function multi-versioning): the project targets baseline x86-64, whose SSE2 loops
// made the peer 2.6–3.4 ms slower at 1080p σ = 2 than an AVX2 build (docs/PERFORMANCE.md), and
// OpenCV's own kernels dispatch to AVX2 at run time the same way.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define AR_PEER_LOOP [[gnu::noinline, gnu::target_clones("arch=x86-64-v3", "default")]]
#else
#define AR_PEER_LOOP [[gnu::noinline]]
#endif

// S_α's argument −2|k·K/α| (for one vectorized exp), then m·S_α(k) = m·sign(k)(1 − e)/(1 + e)
// where covered, exact at ±∞; background garbage (NaN included) is discarded, never propagated.
AR_PEER_LOOP void sAlphaArgRow(int w, const float* __restrict k, float kOverAlpha, float* __restrict u) {
  for (int x = 0; x < w; ++x) u[x] = -2.0f * std::fabs(k[x] * kOverAlpha);
}

AR_PEER_LOOP void sAlphaRow(int w, const float* __restrict k, const float* __restrict m, const float* __restrict e,
                            float* __restrict p) {
  for (int x = 0; x < w; ++x) {
    const float t = std::copysign((1.0f - e[x]) / (1.0f + e[x]), k[x]);
    p[x] = keepIf(m[x] > 0.5f, m[x] * t);
  }
}

// λ (Di Zenzo, largest eigenvalue: both terms ≥ 0, nothing cancels) from the four derivative
// rows, and the argument −2·toL·λ of the tanh remap; λ itself stored only where asked.
AR_PEER_LOOP void lambdaRow(int w, const float* __restrict ax, const float* __restrict ay, const float* __restrict bx,
                            const float* __restrict by, float toL, float* __restrict lambdaOut, float* __restrict arg) {
  const auto lambdaAt = [&](int x) {
    const float n11 = ax[x] * ax[x] + bx[x] * bx[x];
    const float n12 = ax[x] * ay[x] + bx[x] * by[x];
    const float n22 = ay[x] * ay[x] + by[x] * by[x];
    const float h = 0.5f * (n11 - n22);
    return 0.5f * (n11 + n22) + std::sqrt(h * h + n12 * n12);
  };
  if (lambdaOut) {
    for (int x = 0; x < w; ++x) {
      const float lambda = lambdaAt(x);
      lambdaOut[x] = lambda;
      arg[x] = -2.0f * toL * lambda;
    }
  } else {
    for (int x = 0; x < w; ++x) arg[x] = -2.0f * toL * lambdaAt(x);
  }
}

// Section 5's normalization inputs besides the S_α planes: m, a1 = m·n.x, a2 = m·n.y,
// background pixels exact zeros.
AR_PEER_LOOP void maskRow(int w, const float* m, const float* nx, const float* ny, float* __restrict p2, float* __restrict p3,
             float* __restrict p4) {
  for (int x = 0; x < w; ++x) {
    const float mm = m[x];
    const bool covered = mm > 0.5f;
    p2[x] = keepIf(covered, mm);
    p3[x] = keepIf(covered, mm * nx[x]);
    p4[x] = keepIf(covered, mm * ny[x]);
  }
}

// The constants of sections 6–7.
struct TailConstants {
  float expBeta, denMin, eps;
};

// L = E_β(S_αL(λ_n)), k̂* by mask normalization, q = L'/κ (S = k̂*·q).
inline void tailPixel(const float* __restrict ex, const float* __restrict m, const float* __restrict den,
                      const float* __restrict n1, const float* __restrict n2, const TailConstants& c, int x, float& k1s,
                      float& k2s, float& L, float& q) {
  const float L0 = (1.0f - ex[x]) / (1.0f + ex[x]);
  L = L0 / (c.expBeta * (1.0f - L0) + L0);
  const bool ok = (m[x] > 0.5f) & (den[x] > c.denMin);
  const float inv = 1.0f / den[x];
  k1s = keepIf(ok, n1[x] * inv);
  k2s = keepIf(ok, n2[x] * inv);
  const float kappa = std::sqrt(k1s * k1s + k2s * k2s);
  const float t = min1(kappa / c.eps);  // kappa >= 0, eps > 0: no lower clamp needed
  const float Lp = kappa + t * t * (3.0f - 2.0f * t) * (L - kappa);
  q = keepIf(kappa > 0.0f, Lp / kappa);
}

AR_PEER_LOOP void tailRow(const float* __restrict ex, const float* __restrict m, const float* __restrict den,
             const float* __restrict n1, const float* __restrict n2, const TailConstants c, int w,
             float* __restrict k1sRow, float* __restrict k2sRow, float* __restrict LRow, float* __restrict Sx,
             float* __restrict Sy) {
  for (int x = 0; x < w; ++x) {
    float k1s, k2s, L, q;
    tailPixel(ex, m, den, n1, n2, c, x, k1s, k2s, L, q);
    k1sRow[x] = k1s;
    k2sRow[x] = k2s;
    LRow[x] = L;
    Sx[x] = k1s * q;
    Sy[x] = k2s * q;
  }
}

// S alone (PeerOptions::sOnly).
AR_PEER_LOOP void tailRowS(const float* __restrict ex, const float* __restrict m, const float* __restrict den,
              const float* __restrict n1, const float* __restrict n2, const TailConstants c, int w,
              float* __restrict Sx, float* __restrict Sy) {
  for (int x = 0; x < w; ++x) {
    float k1s, k2s, L, q;
    tailPixel(ex, m, den, n1, n2, c, x, k1s, k2s, L, q);
    Sx[x] = k1s * q;
    Sy[x] = k2s * q;
  }
}

// With LOD: S accumulated with this scale's blend weight (1 − t where j = self, t where
// j + 1 = self).
AR_PEER_LOOP void tailRowBlend(const float* __restrict ex, const float* __restrict m, const float* __restrict den,
                  const float* __restrict n1, const float* __restrict n2, const TailConstants c, int w,
                  const float* __restrict jIndex, const float* __restrict tBlend, float self, float* __restrict Sx,
                  float* __restrict Sy) {
  for (int x = 0; x < w; ++x) {
    float k1s, k2s, L, q;
    tailPixel(ex, m, den, n1, n2, c, x, k1s, k2s, L, q);
    const float wgt = keepIf(jIndex[x] == self, 1.0f - tBlend[x]) + keepIf(jIndex[x] + 1.0f == self, tBlend[x]);
    Sx[x] += wgt * k1s * q;
    Sy[x] += wgt * k2s * q;
  }
}

} // namespace

Result<OpenCvPeer> OpenCvPeer::create(const DescriptorParams& params, const PeerOptions& options) {
  AR_TRY(validate(params));
  if (params.lod == LodMode::Map)
    return makeError(ErrorCode::InvalidArgument, "opencv peer: LodMode::Map is not supported (no sigma-map input)");
  if (options.stripes < 0 || options.blockRows < 0)
    return makeError(ErrorCode::InvalidArgument, "opencv peer: stripes and blockRows must be >= 0");
  OpenCvPeer peer;
  peer.params_ = params;
  peer.options_ = options;
  peer.scales_ = pipelineScales(params);
  peer.K_ = scalingK(params.bits);
  peer.stripes_ = options.stripes > 0 ? options.stripes : std::max(1, cv::getNumThreads());
  try {
    for (float s : peer.scales_) {
      Scale k;
      k.sigma = s;
      k.radius = gaussianRadius(s);
      k.smooth = kernelRow(gaussianWeights(s), false);  // even: reversal changes nothing
      k.derivative = kernelRow(gaussianDerivativeWeights(s), true);
      peer.kernels_.push_back(std::move(k));
    }
  } catch (const std::exception& e) {
    return makeError(ErrorCode::Internal, std::string("opencv peer: ") + e.what());
  }
  return peer;
}

Result<void> OpenCvPeer::checkInput(const PeerGBuffer& in) const {
  const cv::Size size = in.nx.size();
  if (size.width <= 0 || size.height <= 0) return makeError(ErrorCode::InvalidArgument, "opencv peer: empty G-buffer");
  struct Named {
    const cv::Mat* m;
    const char* name;
  };
  std::vector<Named> planes = {{&in.nx, "n.x"}, {&in.ny, "n.y"}, {&in.mask, "mask"}, {&in.k1, "k1"}, {&in.k2, "k2"}};
  if (params_.lod == LodMode::Depth) planes.push_back({&in.depth, "depth"});
  for (const Named& p : planes) {
    if (p.m->type() != CV_32FC1)
      return makeError(ErrorCode::InvalidArgument, std::string("opencv peer: plane ") + p.name + " is not CV_32FC1");
    if (p.m->size() != size)
      return makeError(ErrorCode::InvalidArgument, std::string("opencv peer: plane ") + p.name + " is " +
                                                       std::to_string(p.m->cols) + "x" + std::to_string(p.m->rows) +
                                                       ", expected " + std::to_string(size.width) + "x" +
                                                       std::to_string(size.height));
  }
  return {};
}

int OpenCvPeer::blockRowsFor(const Scale& scale, int width) const {
  if (options_.blockRows > 0) return options_.blockRows;
  // Each block re-runs the row pass on its 2R halo rows: blocks of 4R rows keep that under
  // 50 %. At 1920 px wide, 64 rows (seven filtered planes ≈ 3.4 MiB) measured fastest: 32-row
  // blocks pay the halo and per-call overhead, 256-row and whole-stripe blocks fall out of
  // cache (about 2× and 3× slower at σ = 1 on the 2-core test machine).
  const int cacheRows = std::max(16, (64 * 1920) / std::max(width, 1));
  return std::max(4 * scale.radius, cacheRows);
}

void OpenCvPeer::allocate(int width, int height, PeerOutput& out) {
  const bool lod = params_.lod != LodMode::Off;
  for (cv::Mat& p : planes_) p.create(height, width, CV_32F);
  out.Sx.create(height, width, CV_32F);
  out.Sy.create(height, width, CV_32F);
  if (lod) {
    lodIndex_.create(height, width, CV_32F);
    lodT_.create(height, width, CV_32F);
    out.sigma.create(height, width, CV_32F);
  } else {
    out.sigma.release();
  }
  for (cv::Mat* m : {&out.k1s, &out.k2s, &out.lambda, &out.L}) {
    if (lod || options_.sOnly) m->release();
    else m->create(height, width, CV_32F);
  }
  coveredFirst_.resize(static_cast<size_t>(height));
  coveredEnd_.resize(static_cast<size_t>(height));
  scratch_.resize(static_cast<size_t>(stripes_));
  int maxBlock = 1;
  for (const Scale& k : kernels_) maxBlock = std::max(maxBlock, blockRowsFor(k, width));
  maxBlock = std::min(maxBlock, height);
  for (Scratch& s : scratch_) {
    for (cv::Mat& f : s.filtered) f.create(maxBlock, width, CV_32F);
    s.row0.resize(static_cast<size_t>(width));
    s.row1.resize(static_cast<size_t>(width));
  }
}

void OpenCvPeer::prepareRows(const PeerGBuffer& in, PeerOutput& out, int y0, int y1, Scratch& scratch) {
  const int w = in.nx.cols;
  const float kOverAlpha = static_cast<float>(K_ / params_.alpha);
  float* u = scratch.row0.data();
  float* e = scratch.row1.data();
  const bool lod = params_.lod != LodMode::Off;
  const int M = static_cast<int>(scales_.size());
  float logScale[8] = {};
  for (int j = 0; j < M; ++j) logScale[j] = std::log(scales_[static_cast<size_t>(j)]);

  for (int y = y0; y < y1; ++y) {
    const float* m = in.mask.ptr<float>(y);
    const float* nx = in.nx.ptr<float>(y);
    const float* ny = in.ny.ptr<float>(y);
    float* p0 = planes_[0].ptr<float>(y);
    float* p1 = planes_[1].ptr<float>(y);
    float* p2 = planes_[2].ptr<float>(y);
    float* p3 = planes_[3].ptr<float>(y);
    float* p4 = planes_[4].ptr<float>(y);
    // S_α(k) = tanh(k·K/α) = sign(u)·(1 − e^{−2|u|})/(1 + e^{−2|u|}): one vectorized exp per
    // value (sAlphaArgRow, sAlphaRow).
    for (int c = 0; c < 2; ++c) {
      const float* k = (c == 0 ? in.k1 : in.k2).ptr<float>(y);
      sAlphaArgRow(w, k, kOverAlpha, u);
      cv::hal::exp32f(u, e, w);
      sAlphaRow(w, k, m, e, c == 0 ? p0 : p1);
    }
    maskRow(w, m, nx, ny, p2, p3, p4);
    if (options_.skipBackground) {
      // The covered columns of this row (p2 > 0 exactly where covered), while it is in cache.
      int first = 0, end = w;
      while (first < w && !(p2[first] > 0.0f)) ++first;
      while (end > first && !(p2[end - 1] > 0.0f)) --end;
      coveredFirst_[static_cast<size_t>(y)] = first;
      coveredEnd_[static_cast<size_t>(y)] = end;
    }
    if (!lod) continue;

    // σ(p) (section 8), clamped to the scale range, as (j, t) with
    // t = (log σ − log σ_j)/(log σ_{j+1} − log σ_j).
    float* sigma = out.sigma.ptr<float>(y);
    const float lo = scales_.front(), hi = scales_.back();
    switch (params_.lod) {
      case LodMode::Focus:
        for (int x = 0; x < w; ++x) {
          const float dx = static_cast<float>(x) - params_.focusX, dy = static_cast<float>(y) - params_.focusY;
          sigma[x] = params_.sigmaMin + (params_.sigmaMax - params_.sigmaMin) *
                                            smoothstepf(0.0f, params_.focusRadius, std::sqrt(dx * dx + dy * dy));
        }
        break;
      case LodMode::Depth: {
        const float* z = in.depth.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
          const float zz = std::isfinite(z[x]) ? z[x] : params_.depthFar;
          sigma[x] = params_.sigmaNear + (params_.sigmaFar - params_.sigmaNear) *
                                             smoothstepf(params_.depthNear, params_.depthFar, zz);
        }
        break;
      }
      default:
        std::fill(sigma, sigma + w, params_.sigma);
        break;
    }
    for (int x = 0; x < w; ++x) u[x] = std::clamp(sigma[x], lo, hi);
    cv::hal::log32f(u, e, w);
    float* jIndex = lodIndex_.ptr<float>(y);
    float* tBlend = lodT_.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      int j = 0;  // the largest j ≤ M − 2 with σ_j ≤ σ
      for (int i = 1; i + 1 < M; ++i) j += scales_[static_cast<size_t>(i)] <= u[x] ? 1 : 0;
      jIndex[x] = static_cast<float>(j);
      tBlend[x] = (e[x] - logScale[j]) / (logScale[j + 1] - logScale[j]);
    }
    std::fill(out.Sx.ptr<float>(y), out.Sx.ptr<float>(y) + w, 0.0f);
    std::fill(out.Sy.ptr<float>(y), out.Sy.ptr<float>(y) + w, 0.0f);
  }
}

void OpenCvPeer::scaleRows(size_t scaleIndex, PeerOutput& out, int y0, int y1, Scratch& scratch) {
  const Scale& k = kernels_[scaleIndex];
  const int w = planes_[0].cols;
  const int block = blockRowsFor(k, w);
  const bool lod = params_.lod != LodMode::Off;
  const float norm = static_cast<float>(std::pow(static_cast<double>(k.sigma), 2.0 * params_.gamma));
  const float toL = static_cast<float>(norm * K_ / params_.alphaL);
  const float expBeta = std::exp(params_.beta);
  const float eps = params_.epsilon;
  const float denMin = static_cast<float>(kMaskDenominatorThreshold);
  const float self = static_cast<float>(scaleIndex);
  float* arg = scratch.row0.data();
  float* ex = scratch.row1.data();

  const int h = planes_[0].rows;
  const bool onlyS = lod || options_.sOnly;
  for (int b0 = y0; b0 < y1; b0 += block) {
    const int b1 = std::min(b0 + block, y1);
    // The columns [x0, x1) where an output of rows [b0, b1) can be non-zero (skipBackground).
    int x0 = 0, x1 = w;
    if (options_.skipBackground) {
      // S alone: the covered pixels of the block's rows; every channel: any covered pixel
      // within R rows and R columns.
      const int r0 = onlyS ? b0 : std::max(0, b0 - k.radius), r1 = onlyS ? b1 : std::min(h, b1 + k.radius);
      x0 = w;
      x1 = 0;
      for (int y = r0; y < r1; ++y) {
        x0 = std::min(x0, coveredFirst_[static_cast<size_t>(y)]);
        x1 = std::max(x1, coveredEnd_[static_cast<size_t>(y)]);
      }
      if (!onlyS && x0 < x1) {
        x0 = std::max(0, x0 - k.radius);
        x1 = std::min(w, x1 + k.radius);
      }
      // On multiples of 32 columns (or the row's end): OpenCV's filters and exp32f and the
      // per-pixel loops round a pixel in a SIMD lane and in a scalar tail differently, and they
      // start their SIMD groups at the range's first column, so that a range starting anywhere
      // else gave S values 1–2 ulp off those of the whole row or of the other channel set
      // (1.8e-7 at σ = 0.5 for one random G-buffer in 83 × 61). Aligned, every pixel sits at the
      // same place in its group in every form.
      if (x0 < x1) {
        x0 = x0 / 32 * 32;
        x1 = std::min(w, (x1 + 31) / 32 * 32);
      }
      x1 = std::max(x0, x1);
    }
    const int cols = x1 - x0;
    if (cols > 0) {
      // A row and column range of the whole plane: without BORDER_ISOLATED OpenCV reads the R
      // halo rows and columns beyond it from the plane and replicates only at the image's edges.
      for (int f = 0; f < 7; ++f) {
        const FilterSpec& spec = kFilters[f];
        cv::Mat dst = scratch.filtered[f](cv::Rect(0, 0, cols, b1 - b0));
        cv::sepFilter2D(planes_[spec.plane](cv::Rect(x0, b0, cols, b1 - b0)), dst, CV_32F,
                        spec.dx ? k.derivative : k.smooth, spec.dy ? k.derivative : k.smooth, cv::Point(-1, -1), 0.0,
                        cv::BORDER_REPLICATE);
      }
    }
    for (int y = b0; y < b1; ++y) {
      // Outside [x0, x1) every output is exactly zero (with LOD: nothing to add).
      if (!lod) {
        for (cv::Mat* o : {&out.Sx, &out.Sy, &out.k1s, &out.k2s, &out.lambda, &out.L}) {
          if (o->empty()) continue;
          float* row = o->ptr<float>(y);
          std::fill(row, row + x0, 0.0f);
          std::fill(row + x1, row + w, 0.0f);
        }
      }
      if (cols == 0) continue;
      const int r = y - b0;
      const float* n1 = scratch.filtered[0].ptr<float>(r);
      const float* n2 = scratch.filtered[1].ptr<float>(r);
      const float* den = scratch.filtered[2].ptr<float>(r);
      const float* ax = scratch.filtered[3].ptr<float>(r);
      const float* ay = scratch.filtered[4].ptr<float>(r);
      const float* bx = scratch.filtered[5].ptr<float>(r);
      const float* by = scratch.filtered[6].ptr<float>(r);
      const float* m = planes_[2].ptr<float>(y) + x0;
      float* lambdaOut = onlyS ? nullptr : out.lambda.ptr<float>(y) + x0;
      float* sx = out.Sx.ptr<float>(y) + x0;
      float* sy = out.Sy.ptr<float>(y) + x0;

      // Pass 1: λ and the argument of the tanh remap (lambdaRow).
      lambdaRow(cols, ax, ay, bx, by, toL, lambdaOut, arg);
      cv::hal::exp32f(arg, ex, cols);

      // Pass 2: L, k̂*, S (tailRow).
      const TailConstants tc{expBeta, denMin, eps};
      if (!lod && options_.sOnly)
        tailRowS(ex, m, den, n1, n2, tc, cols, sx, sy);
      else if (!lod)
        tailRow(ex, m, den, n1, n2, tc, cols, out.k1s.ptr<float>(y) + x0, out.k2s.ptr<float>(y) + x0,
                out.L.ptr<float>(y) + x0, sx, sy);
      else
        tailRowBlend(ex, m, den, n1, n2, tc, cols, lodIndex_.ptr<float>(y) + x0, lodT_.ptr<float>(y) + x0, self, sx, sy);
    }
  }
}

Result<void> OpenCvPeer::run(const PeerGBuffer& in, PeerOutput& out) {
  AR_TRY(checkInput(in));
  try {
    const int w = in.nx.cols, h = in.nx.rows;
    allocate(w, h, out);
    const int stripes = std::min(stripes_, h);
    auto forStripes = [&](auto&& body) {
      cv::parallel_for_(cv::Range(0, stripes), [&](const cv::Range& range) {
        for (int s = range.start; s < range.end; ++s)
          body(h * s / stripes, h * (s + 1) / stripes, scratch_[static_cast<size_t>(s)]);
      }, stripes);
    };
    // The filter inputs of every row must exist before any stripe reads its halo.
    forStripes([&](int y0, int y1, Scratch& s) { prepareRows(in, out, y0, y1, s); });
    for (size_t j = 0; j < kernels_.size(); ++j)
      forStripes([&](int y0, int y1, Scratch& s) { scaleRows(j, out, y0, y1, s); });
  } catch (const cv::Exception& e) {
    return makeError(ErrorCode::Internal, std::string("opencv peer: ") + e.what());
  } catch (const std::exception& e) {
    return makeError(ErrorCode::Internal, std::string("opencv peer: ") + e.what());
  }
  return {};
}

} // namespace ar::peer
