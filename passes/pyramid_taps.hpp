#pragma once
/// @file pyramid_taps.hpp
/// The kernels of the pyramid fast mode (FilterMode::Pyramid, DescriptorParams::filter).
///
/// Level l of the pyramid holds the filter inputs of SPEC sections 5–6 (m·k̂1, m·k̂2, m,
/// m·n.x, m·n.y) reduced l times: each reduction filters with the binomial [1 4 6 4 1]/16
/// along x and y (clamp-to-edge) and keeps the even samples, so coarse pixel i stands at fine
/// pixel 2^l·i and the whole chain is one fine-domain kernel P_l (pyramidPrefilter()).
/// A coarse kernel c applied at level l acts on the fine image as K(u) = Σ_t c(t)·P_l(u − 2^l t).
/// Back at full resolution, fine pixel 2^l·i + ph reads coarse pixels i − 2 .. i + 3 with the
/// quintic Lagrange weights of t = ph/2^l (pyramidInterpolationWeights()), so at phase ph the
/// fine image sees K_ph(u) = Σ_q w_q(t)·K(u + (q − 2)·2^l − ph).
/// designPyramidKernels() chooses c, in least squares over u and every phase ph, so that K_ph
/// matches SPEC section 4's truncated kernel g (or g') of the scale σ, subject to Σ_u K(u) = 1 for the
/// smoothing and the ramp response Σ_u −u·K(u) = 1 for the derivative (so a derivative
/// comes out per fine pixel, as SPEC's). Matching the truncated kernel matters: an ideal,
/// untruncated Gaussian already differs from SPEC's 3σ-truncated one by up to 0.04 in S
/// (docs/PERFORMANCE.md), five times the fast mode's budget.
#include <array>
#include <vector>

namespace ar {

/// The most reductions the fast mode uses (σ ≥ 32 at pyramidMinSigma 2).
inline constexpr int kPyramidMaxLevel = 4;

/// Coarse samples per axis of the expansion's interpolation: offsets −2 .. 3 around the cell.
inline constexpr int kPyramidInterpolationTaps = 6;

/// The quintic Lagrange weights of the coarse samples at offsets −2 .. 3 for a position
/// t ∈ [0, 1) inside the cell (exact for polynomials of degree 5; t = 0 gives the sample).
/// glsl/pyramid_expand.comp evaluates the same products in float.
std::array<double, kPyramidInterpolationTaps> pyramidInterpolationWeights(double t);

/// The level a scale is filtered at: the largest l ≤ kPyramidMaxLevel with
/// σ / 2^l ≥ minCoarseSigma (0 = exact, at full resolution).
int pyramidLevel(float sigma, float minCoarseSigma);

/// Size of a level: ceil(size / 2^l) (coarse pixel i at fine pixel 2^l·i, the last one
/// covering the last fine pixel or beyond).
unsigned pyramidLevelSize(unsigned size, int level);

/// P_l: the fine-pixel weights of `level` reductions for the coarse sample at 0, index
/// u + half with half = 2·(2^l − 1); {1} for level 0.
std::vector<double> pyramidPrefilter(int level);

/// The coarse kernels of scale σ at `level` ≥ 1: radius Rc = ceil((3σ + half)/2^l), entry
/// t + Rc; `smoothing` and `derivative` as described above (double).
struct PyramidKernels {
  int level = 0;
  int radius = 0;
  std::vector<double> smoothing, derivative;
};
PyramidKernels designPyramidKernels(float sigma, int level);

/// The fine-domain kernel K of a coarse kernel (index u + U, U = Rc·2^l + half), for tests.
std::vector<double> pyramidEffectiveKernel(const std::vector<double>& coarse, int level);

} // namespace ar
