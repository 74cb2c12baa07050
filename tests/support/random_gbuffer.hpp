#pragma once
/// @file random_gbuffer.hpp
/// Test inputs for the descriptor: fresh random G-buffers (a new seed every run, to be
/// printed on failure) and analytic image-space G-buffers whose descriptor is known
/// (orthographic sphere, cylinder, tilted plane), plus the float32 form that GPU tests
/// upload.
///
/// Typical use:
///   const uint32_t seed = ar::test::freshSeed();
///   SCOPED_TRACE(ar::test::seedTrace(seed));
///   const ar::ref::GBuffer gb = ar::test::randomGBuffer(37, 23, seed);

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tests/support/reference.hpp"

namespace ar::test {

/// A seed from std::random_device (a different one every run).
uint32_t freshSeed();
/// "seed = 1234 (rerun with AR_TEST_SEED=1234)"-style line for SCOPED_TRACE. When the
/// environment variable AR_TEST_SEED is set, freshSeed() returns it instead, so that a
/// failure can be replayed.
std::string seedTrace(uint32_t seed);

/// Shape of a random G-buffer.
struct RandomGBufferOptions {
  double curvatureScale = 4.0;  ///< |k| up to about this (both signs, k1 ≥ k2)
  double maxTilt = 0.9;         ///< |(n.x, n.y)| ≤ maxTilt, so n.z ≥ sqrt(1 − maxTilt²) > 0
  double coverage = 0.6;        ///< rough fraction of covered pixels
  int specks = 4;               ///< single-pixel holes and single-pixel islands, each
  /// Background pixels (mask 0) hold zeros by default, as a cleared render target does;
  /// true fills them with wild values (NaN included) to prove that they never leak.
  bool garbageBackground = false;
};

/// A w×h random G-buffer (any size ≥ 1, non-square and odd welcome): smooth-ish unit
/// normals with n.z > 0 (sums of random low-frequency waves plus a little per-pixel noise),
/// curvatures of both signs with k1 ≥ k2, positive depth, and a mask with holes and islands
/// (a thresholded random field plus isolated single pixels). Deterministic in `seed`.
ref::GBuffer randomGBuffer(int w, int h, uint32_t seed, const RandomGBufferOptions& options = {});

/// Orthographic sphere of radius `radius` pixels centred on pixel (cx, cy) (image
/// coordinates, y down): n = ((x − cx)/R, −(y − cy)/R, sqrt(1 − ...)), k1 = k2 = `curvature`
/// (default 1/R: convex, outward normals; pass a negative value for the inside of a bowl),
/// depth = depthCentre − R·n.z, mask 1 inside the disc |p − c| < R.
ref::GBuffer sphereGBuffer(int w, int h, double cx, double cy, double radius, double curvature = 0.0,
                           double depthCentre = 100.0);

/// Orthographic cylinder of radius R pixels with its axis vertical (along image y) through
/// column cx, covering every row: n = ((x − cx)/R, 0, sqrt(1 − ...)), k1 = 1/R, k2 = 0,
/// mask 1 where |x − cx| < R. Its convexity points along +k1, so S ∥ (1, 0).
ref::GBuffer cylinderGBuffer(int w, int h, double cx, double radius, double depthAxis = 100.0);

/// `gb` covered only where `covered(x, y)` holds: the mask set to 0 elsewhere, every other
/// channel left as it is (so the new background holds what a covered pixel held: garbage).
ref::GBuffer coveredOnly(const ref::GBuffer& gb, const std::function<bool(int, int)>& covered);

/// A plane covering the whole image, normal normalize(a, b, 1) (so n.z > 0), zero
/// curvature, depth linear in (x, y) consistent with the orthographic slope.
ref::GBuffer planeGBuffer(int w, int h, double a, double b, double depthCentre = 100.0);

/// The float32 form of a G-buffer, as GPU tests upload it: row-major, normal interleaved
/// xyz, one float per pixel for the other channels.
struct GBufferF {
  int w = 0, h = 0;
  std::vector<float> normal;  ///< 3·w·h
  std::vector<float> k1, k2, depth, mask;
};

/// Rounds every value to float.
GBufferF toFloat(const ref::GBuffer& gb);
/// Back to double, exactly (so the reference can run on exactly what the GPU saw).
ref::GBuffer toDouble(const GBufferF& gb);
/// toDouble(toFloat(gb)): the G-buffer rounded to float precision.
ref::GBuffer roundToFloat(const ref::GBuffer& gb);

} // namespace ar::test
