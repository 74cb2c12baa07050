#pragma once
/// @file pyramid_reference.hpp
/// The double-precision CPU reference of the pyramid fast mode (FilterMode::Pyramid,
/// passes/pyramid_taps.hpp), written from that description: the five filter inputs on the
/// G-buffer extended by clamp-to-edge (far beyond what any filter reads), `level` binomial
/// reductions (even samples), the designed coarse kernels
/// (designPyramidKernels(), whose match to SPEC's kernels is tested on its own), quintic
/// Lagrange reconstruction at fine pixel p (coarse position p / 2^l, the weights of
/// pyramidInterpolationWeights()), then sections 5–7
/// per pixel with the reference's own helpers. Level 0 is descriptorAtScale() itself.
#include "tests/support/reference.hpp"

namespace ar::ref {

ScaleChannels pyramidDescriptorAtScale(const GBuffer& gb, const DescriptorParams& params, double sigma, int level);

} // namespace ar::ref
