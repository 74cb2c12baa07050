#pragma once
/// @file params.hpp
/// Every parameter of the Apparent Relief descriptor (SPEC.md sections 3-8), its default and
/// its allowed range, plus the small numeric helpers that the GPU passes and the CPU
/// reference share: the scaling constant K, the Gaussian kernels of SPEC section 4 and the
/// geometric LOD scales of section 8.
///
/// Defaults are SPEC's. Where SPEC gives none, this file decides and says so with (choice).

#include <string>
#include <vector>

#include "engine/core/result.hpp"

namespace ar {

/// How the scaling constant α of SPEC section 3 is obtained.
enum class AlphaMode : int {
  Auto = 0,   ///< 90th percentile of max(|k1|,|k2|) over the mesh's vertices (SPEC default);
              ///< the mesh stage resolves it once per mesh and writes it into `alpha`
  Fixed = 1,  ///< `alpha` as given
};

/// Where the per-pixel target scale σ(p) of SPEC section 8 comes from.
enum class LodMode : int {
  Off = 0,      ///< no LOD blend: one pipeline at `sigma` (the default)
  Uniform = 1,  ///< blend of the M scales at σ(p) = `sigma` everywhere
  Depth = 2,    ///< σ_near at z_near to σ_far at z_far, smoothstep in between
  Focus = 3,    ///< σ_min at the focus point, σ_max at distance ≥ focusRadius
  Map = 4,      ///< a user image of σ values, supplied to the pass (not a file here)
};

/// Lower-case name of a LOD mode ("off", "uniform", "depth", "focus", "map"), as written
/// into the EXR attribute `ar.lod` and accepted on command lines.
const char* lodModeName(LodMode mode);

/// Inverse of lodModeName; InvalidArgument naming the accepted values otherwise.
Result<LodMode> parseLodMode(const std::string& name);

/// How the Gaussian filters of SPEC sections 5 and 6 are computed.
enum class FilterMode : int {
  Exact = 0,    ///< SPEC section 4's kernels at full resolution (the default and the reference)
  /// Fast mode for large scales: a scale σ ≥ 2·pyramidMinSigma is filtered on a copy of the
  /// G-buffer's filter inputs reduced l times by 2 (binomial 5-tap prefilter, l the most
  /// with σ/2^l ≥ pyramidMinSigma, at most 4), with coarse kernels designed so that the whole
  /// (prefilter ∘ coarse kernel ∘ interpolation) matches SPEC's truncated g and g' in least
  /// squares, then read back at full resolution by quintic interpolation before the per-pixel steps
  /// (sections 5–7, unchanged). Smaller scales stay exact. Error against Exact: measured and
  /// stated in docs/PERFORMANCE.md ("Pyramid fast mode").
  Pyramid = 1,
};
/// "exact" or "pyramid", as written into the EXR attribute `ar.filter` and on command lines.
const char* filterModeName(FilterMode mode);
/// Inverse of filterModeName; InvalidArgument naming the accepted values otherwise.
Result<FilterMode> parseFilterMode(const std::string& name);

/// The parameters of the descriptor. Plain data: copy freely, check with validate().
/// Units: σ values and focus coordinates in pixels; α in the mesh's curvature units
/// (1/length); depths in mesh units (linear depth, SPEC section 2).
struct DescriptorParams {
  // --- Scales (SPEC sections 4-6) ---------------------------------------------------------
  /// Gaussian scale σ of the single-scale pipeline, and σ(p) of `LodMode::Uniform`.
  /// Range [0.5, 64]. Default 2 px **(choice)**: SPEC gives none; 2 px (kernel radius 6)
  /// keeps the paper's fine detail while suppressing per-pixel interpolation noise.
  float sigma = 2.0f;

  // --- Convexity (SPEC sections 3 and 5) -------------------------------------------------
  /// Whether `alpha` is resolved from the mesh (SPEC default `auto`) or fixed by the user.
  AlphaMode alphaMode = AlphaMode::Auto;
  /// Curvature scaling α > 0, finite. With `AlphaMode::Auto` this holds the resolved value
  /// (1 until the mesh stage has resolved it **(choice)**, so the struct is always valid).
  float alpha = 1.0f;
  /// Number of bits B of the scaling constant K = atanh((2^B − 2)/(2^B − 1)). Range [2, 24]
  /// **(choice)**: B = 1 gives K = 0, and beyond 24 bits a float cannot tell 1 − 2^−B from 1.
  int bits = 8;

  // --- Curvedness (SPEC section 6) -------------------------------------------------------
  /// Scale-normalization exponent: λ_n = σ^(2γ)·λ. Range [0, 2] **(choice)**; 1 is
  /// Lindeberg's γ-normalization, 0 switches normalization off.
  float gamma = 1.0f;
  /// Whether αL is fixed or resolved from the first frame (SPEC section 6's automatic αL):
  /// with `AlphaMode::Auto` the host renders the first frame once, sets `alphaL` to
  /// autoAlphaL() of its λ and holds it for the whole sequence. Default Auto **(choice)**,
  /// chosen by measurement (docs/STYLES.md, "Curvedness scaling αL").
  AlphaMode alphaLMode = AlphaMode::Auto;
  /// Percentile (0, 100] of λ_n over the covered pixels that `auto` takes as αL. Default 85
  /// **(choice)**, measured (docs/STYLES.md).
  float alphaLPercentile = 85.0f;
  /// Scaling of λ_n to the unit range: L0 = S_αL(λ_n). Range (0, 1e6], finite **(choice)**.
  /// With `alphaLMode` Auto this holds the resolved value (0.1 until it is resolved).
  float alphaL = 0.1f;
  /// Emphasis E_β on L0 (0 = identity). Range [−10, 10] **(choice)**: exp(±10) already
  /// saturates L to 0 or 1 at 8-bit precision.
  float beta = 0.0f;

  // --- Combination (SPEC section 7) ------------------------------------------------------
  /// Width ε of the smooth transition near κ = 0. Range (0, 1].
  float epsilon = 0.05f;

  // --- Multi-scale LOD blend (SPEC section 8) --------------------------------------------
  /// Source of the per-pixel target scale σ(p). Default Off **(choice)**.
  LodMode lod = LodMode::Off;
  /// Number M of scales σ_j. Range [2, 8] **(choice)**: two is the least that can blend,
  /// and eight geometric steps over the widest σ range (0.5..64) are already < 2× apart.
  int scales = 4;
  /// Smallest and largest scale σ_0, σ_{M−1}; both in [0.5, 64], sigmaMin < sigmaMax.
  float sigmaMin = 1.0f;
  float sigmaMax = 8.0f;
  /// `LodMode::Depth`: linear depths z_near < z_far (finite, z_near ≥ 0) and the scales
  /// at them (both in [0.5, 64]). Defaults **(choice)**: fine detail close to the camera,
  /// coarse far away: σ_near = 1 at depth 1, σ_far = 8 at depth 10.
  float depthNear = 1.0f;
  float depthFar = 10.0f;
  float sigmaNear = 1.0f;
  float sigmaFar = 8.0f;
  /// `LodMode::Focus`: focus point f in pixel coordinates (x = column, y = row, the pixel
  /// (x, y) itself, not its centre) and radius r > 0 (finite) at which σ reaches sigmaMax.
  /// Defaults **(choice)**: the point (0, 0) and r = 256 px; hosts set the point per frame.
  float focusX = 0.0f;
  float focusY = 0.0f;
  float focusRadius = 256.0f;

  // --- Filtering (speed; the definition stays SPEC's) ------------------------------------
  /// Exact (default) or the pyramid fast mode, for the single scale and every LOD scale.
  FilterMode filter = FilterMode::Exact;
  /// FilterMode::Pyramid: the smallest σ, in pixels of the reduced level, that a scale is
  /// filtered at. Range [2, 64] **(choice)**; default 2 (σ = 4 on level 1, 8 on level 2):
  /// max |ΔS| ≤ 0.005 against Exact on the measured scenes, within the mode's budget of 0.01
  /// (docs/PERFORMANCE.md); below 2 the interpolation error grows past it.
  float pyramidMinSigma = 2.0f;
};

/// Allowed range of σ (SPEC section 4), shared by sigma, sigmaMin/Max and sigmaNear/Far.
inline constexpr float kSigmaLowest = 0.5f;
inline constexpr float kSigmaHighest = 64.0f;
/// Mask-normalization threshold of SPEC section 5: below it a pixel has no covered support.
inline constexpr double kMaskDenominatorThreshold = 1e-6;

/// Checks every field against its documented range, whatever the LOD mode (so a params
/// block is valid or not independently of which mode later reads it). On failure returns
/// InvalidArgument whose message names the parameter, its value and the allowed range,
/// e.g. "sigma = 100 is outside [0.5, 64]"; non-finite values are rejected the same way.
Result<void> validate(const DescriptorParams& params);

/// The scaling constant K = atanh((2^B − 2)/(2^B − 1)) of SPEC section 3, in double
/// K(8) = atanh(254/255) = ½·ln(509) ≈ 3.116224. (SPEC section 3 prints "≈ 3.10630", which
/// does not satisfy its own formula; the formula is the definition.) Precondition:
/// 2 ≤ bits ≤ 24 (validate() checks it).
double scalingK(int bits);

/// Kernel radius R = ceil(3σ) of SPEC section 4; the kernels below have 2R + 1 taps.
int gaussianRadius(float sigma);

/// Smoothing kernel g(t) = e(t)/Σe(u), e(t) = exp(−t²/(2σ²)), t = −R..R, stored at index
/// t + R. Computed in double and rounded to float once, so it sums to 1 within float
/// rounding. Precondition: σ in [0.5, 64].
std::vector<float> gaussianWeights(float sigma);

/// Derivative kernel g'(t) = −t·e(t)/Σu²e(u), index t + R. With (f ⊗ h)(x) = Σ_t f(x−t)h(t)
/// the response to the ramp f(x) = x is +1: f ⊗ g' is df/dx in units per pixel.
/// Precondition: σ in [0.5, 64].
std::vector<float> gaussianDerivativeWeights(float sigma);
/// The same two kernels before the rounding to float (the pyramid's coarse kernels are fitted
/// to these, passes/pyramid_taps.hpp).
std::vector<double> gaussianWeightsExact(float sigma);
std::vector<double> gaussianDerivativeWeightsExact(float sigma);

/// The automatic αL of SPEC section 6: the `percentile`-th percentile (0 < p ≤ 100, linear
/// interpolation between order statistics, numpy's default: position p/100·(n − 1) in the
/// sorted values) of λ_n = σ^(2γ)·λ over the pixels with mask > 0.5. `lambda` and `mask` are
/// per-pixel planes of the same size (the `lambda` and `mask` channels of SPEC section 11,
/// λ before normalization, at the single scale σ). InvalidArgument when the sizes differ,
/// no pixel is covered, or the percentile is not positive (a frame whose normals do not vary).
Result<float> autoAlphaL(const std::vector<float>& lambda, const std::vector<float>& mask, float sigma, float gamma,
                         float percentile);

/// The M geometric LOD scales σ_j = σ_min·(σ_max/σ_min)^(j/(M−1)), j = 0..M−1 (first and
/// last exactly sigmaMin and sigmaMax). Precondition: validate(params) succeeded.
std::vector<float> lodScales(const DescriptorParams& params);

/// The scales a descriptor pipeline computes: {sigma} with LodMode::Off, else lodScales().
std::vector<float> pipelineScales(const DescriptorParams& params);

/// The constants the kernels take as push constants, each folded in double (one float
/// rounding instead of several): K/α of S_α (SPEC section 3), σ^(2γ)·K/αL of λ's
/// normalization and scaling and exp(β) of E_β (section 6).
float scalingOverAlpha(const DescriptorParams& params);
float curvednessScale(float sigma, const DescriptorParams& params);
float emphasisExp(const DescriptorParams& params);

} // namespace ar
