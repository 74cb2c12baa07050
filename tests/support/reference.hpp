#pragma once
/// @file reference.hpp
/// The double-precision CPU reference of SPEC.md sections 3-8: the definition every GPU pass
/// is tested against. Written for clarity, not speed (separable 1-D passes, nothing more).
///
/// Conventions, all SPEC's:
/// - pixel (x, y): x = column, y = row (top row 0); images are stored row-major with
///   interleaved channels;
/// - convolution (f ⊗ h)(x) = Σ_t f(x − t)·h(t), t = −R..R, R = ceil(3σ);
/// - outside the image every channel (the mask included) reads as the nearest edge pixel;
/// - the mask is 0 (background) or 1 (covered); a pixel counts as covered when m > 0.5, and
///   background values of the other channels never enter a result (they may be garbage).
///
/// Programmer errors (mismatched sizes, invalid parameters) throw std::invalid_argument:
/// this is test code, and GoogleTest reports the exception as a failure.

#include <cstddef>
#include <vector>

#include "engine/descriptor/params.hpp"

namespace ar::ref {

/// A w×h image of c double channels, row-major, channels interleaved.
struct ImageD {
  int w = 0, h = 0, c = 1;
  std::vector<double> data;

  ImageD() = default;
  ImageD(int width, int height, int channels = 1, double fill = 0.0)
      : w(width), h(height), c(channels),
        data(static_cast<size_t>(width) * static_cast<size_t>(height) * static_cast<size_t>(channels), fill) {}

  size_t index(int x, int y, int ch = 0) const {
    return (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) * static_cast<size_t>(c) +
           static_cast<size_t>(ch);
  }
  double& at(int x, int y, int ch = 0) { return data[index(x, y, ch)]; }
  double at(int x, int y, int ch = 0) const { return data[index(x, y, ch)]; }
  /// Clamp-to-edge read (SPEC section 0): coordinates outside the image take the nearest
  /// edge pixel.
  double clamped(int x, int y, int ch = 0) const;
  /// One channel as its own one-channel image.
  ImageD channel(int ch) const;
};

/// The input of the descriptor (SPEC section 2), in double. Background pixels (mask 0) may
/// hold anything in the other channels.
struct GBuffer {
  int w = 0, h = 0;
  ImageD normal;  ///< 3 channels: camera-space unit normal (n.x, n.y, n.z)
  ImageD k1, k2;  ///< raw curvatures, k1 ≥ k2
  ImageD depth;   ///< linear depth (−z in camera space)
  ImageD mask;    ///< 1 covered, 0 background

  GBuffer() = default;
  /// All channels zero, normal (0, 0, 1), depth 1, mask 0.
  GBuffer(int width, int height);
};

// --- Section 3: scaling and emphasis ------------------------------------------------------

/// K = atanh((2^B − 2)/(2^B − 1)).
double scalingK(int bits);
/// S_α(x) = tanh(x·K/α).
double scaling(double x, double alpha, double K);
/// E_β(x) = x / (exp(β)(1 − x) + x), the appendix's emphasis (SPEC sections 6 and 10).
double emphasis(double x, double beta);
/// GLSL smoothstep(e0, e1, x) and mix(a, b, t) = a + t(b − a).
double smoothstep(double e0, double e1, double x);
double mix(double a, double b, double t);

// --- Section 4: kernels and convolution ---------------------------------------------------

/// R = ceil(3σ).
int kernelRadius(double sigma);
/// g(t) = e(t)/Σe(u), stored at index t + R.
std::vector<double> gaussianKernel(double sigma);
/// g'(t) = −t·e(t)/Σu²e(u), stored at index t + R.
std::vector<double> gaussianDerivativeKernel(double sigma);
/// (f ⊗ h) along x (each row), every channel, clamp-to-edge. h has odd length 2R + 1.
ImageD convolveX(const ImageD& f, const std::vector<double>& h);
/// (f ⊗ h) along y (each column), every channel, clamp-to-edge.
ImageD convolveY(const ImageD& f, const std::vector<double>& h);
/// Separable 2-D convolution: convolveY(convolveX(f, hx), hy).
ImageD convolve2D(const ImageD& f, const std::vector<double>& hx, const std::vector<double>& hy);

// --- Section 5: curvature smoothing -------------------------------------------------------

/// k̂i* = [g ⊗ (m·S_α(ki))] / [g ⊗ m] where m = 1 and the denominator > 1e−6, 0 elsewhere.
struct SmoothedCurvature {
  ImageD k1s, k2s;
};
SmoothedCurvature smoothCurvatures(const GBuffer& gb, double alpha, double K, double sigma);

// --- Section 6: curvedness ----------------------------------------------------------------

/// ∇a_c of a_c = m·n_c, c ∈ {1, 2}: a_c ⊗ g_x and a_c ⊗ g_y.
struct NormalGradients {
  ImageD dxa1, dya1, dxa2, dya2;
};
NormalGradients normalGradients(const GBuffer& gb, double sigma);

/// Largest eigenvalue of the symmetric PSD tensor [[n11, n12], [n12, n22]], in the form
/// λ = (n11 + n22)/2 + hypot((n11 − n22)/2, n12). For the *largest* eigenvalue both terms
/// are ≥ 0, so nothing cancels; hypot avoids the squares, which would underflow to 0 (or
/// overflow) long before the result does, and is exact to an ulp when n11 ≈ n22, n12 ≈ 0.
double diZenzoLambda(double n11, double n12, double n22);

/// λ per pixel from the gradients (SPEC section 6, before normalization).
ImageD diZenzoLambda(const NormalGradients& g);

// --- Sections 5-7 at one scale ------------------------------------------------------------

/// Every intermediate channel of SPEC section 11 at one σ. lambda and L are defined at
/// every pixel (the silhouette responds on both of its sides); k1s, k2s and S are 0 on the
/// background. S is stored as two one-channel images.
struct ScaleChannels {
  double sigma = 0.0;
  ImageD k1s, k2s;  ///< section 5
  ImageD lambda;    ///< section 6, λ before normalization
  ImageD L;         ///< section 6, E_β(S_αL(σ^(2γ)·λ))
  ImageD Sx, Sy;    ///< section 7
};

/// The whole chain of SPEC sections 5-7 at scale σ: α = params.alpha as given (an `auto`
/// α must have been resolved by the caller), K from params.bits, γ, αL, β, ε from params.
ScaleChannels descriptorAtScale(const GBuffer& gb, const DescriptorParams& params, double sigma);

/// Section 7 at one pixel: S from (k̂1*, k̂2*) and L, given m and ε. Exposed for tests.
void combine(double k1s, double k2s, double L, double mask, double epsilon, double& Sx, double& Sy);

// --- Section 8: LOD blend -----------------------------------------------------------------

/// The geometric scales σ_j (double; first and last exactly sigmaMin, sigmaMax).
std::vector<double> lodScales(const DescriptorParams& params);

/// σ(p) for params.lod: Off and Uniform give params.sigma; Depth smoothsteps from sigmaNear
/// at depthNear to sigmaFar at depthFar (non-finite depth reads as far); Focus follows
/// σ_min + (σ_max − σ_min)·smoothstep(0, r, |p − f|) with p = (x, y); Map copies sigmaMap
/// (required, same size, one channel).
ImageD targetSigma(const GBuffer& gb, const DescriptorParams& params, const ImageD* sigmaMap = nullptr);

/// The blend of SPEC section 8 at one pixel: given the scales and per-scale values v_j,
/// clamp σ to [σ_0, σ_{M−1}], pick σ_j ≤ σ ≤ σ_{j+1}, t = log(σ/σ_j)/log(σ_{j+1}/σ_j),
/// return (1 − t)v_j + t·v_{j+1}.
double blendScales(const std::vector<double>& scales, const std::vector<double>& values, double sigma);

/// The descriptor as the module outputs it.
struct Descriptor {
  ImageD Sx, Sy;                     ///< S, after the LOD blend when one is used
  ImageD sigma;                      ///< σ(p)
  std::vector<ScaleChannels> levels; ///< Off: the one pipeline at params.sigma; else one per σ_j
};

/// The full descriptor: validates params (throws std::invalid_argument on failure), then
/// either one pipeline at params.sigma (LodMode::Off) or the M pipelines at σ_j blended at
/// σ(p) (every other mode).
Descriptor descriptor(const GBuffer& gb, const DescriptorParams& params, const ImageD* sigmaMap = nullptr);

} // namespace ar::ref
