#pragma once
/// @file stats.hpp
/// Summary statistics of repeated timings, and the classification of the frame graph's
/// passes into the stages the harness reports.

#include <string>
#include <vector>

namespace ar::bench {

/// Robust summary of n samples (milliseconds): median and spread. Quartiles use linear
/// interpolation between order statistics (the "type 7" rule of R and NumPy).
struct Summary {
  int n = 0;
  double median = 0.0, min = 0.0, max = 0.0, q1 = 0.0, q3 = 0.0, mean = 0.0;
};

/// Summary of `samples`; all zero when empty.
Summary summarize(std::vector<double> samples);

/// The stage a pass of the frame graph belongs to, by its name's prefix.
enum class Stage : int {
  Raster = 0,      ///< GBufferRaster, NormalLevelsRaster* (SPEC section 2)
  Descriptor = 1,  ///< DescriptorH/V, and the reference passes CurvatureSmooth*, NormalGradient*, Curvedness*, DescriptorCombine* (sections 3-7)
  Lod = 2,         ///< LodSigma, LodBlend.* (section 8)
  Style = 3,       ///< relief lookup and every style pass (sections 9-10)
};
inline constexpr int kStageCount = 4;
const char* stageName(Stage stage);
Stage classifyPass(const std::string& passName);

/// A pass name with the per-scale tag removed ("CurvatureSmoothH.s2" -> "CurvatureSmoothH"),
/// so that passes of the M scales of an LOD frame add up in one line.
std::string passFamily(const std::string& passName);

} // namespace ar::bench
