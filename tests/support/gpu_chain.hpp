#pragma once
// GPU test helpers shared by the graph, descriptor and fast-mode tests: the compile options
// every GPU test graph uses (poisoned images), reading a graph image back, and the whole
// descriptor chain run on a reference G-buffer with every channel exported.

#include <memory>
#include <vector>

#include "engine/graph/compiled_graph.hpp"
#include "passes/descriptor_chain.hpp"
#include "tests/support/gpu_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace ar::test {

/// Every graph-created image is filled with NaN just before its first writer, so that an
/// unwritten pixel reads NaN, which no tolerance accepts.
extern const CompileOptions kPoison;

/// A graph image read back as floats (channels interleaved), after the recording that wrote it.
Result<std::vector<float>> readOutput(const CompiledGraph& cg, ImageHandle h);

/// A compiled descriptor chain on an uploaded G-buffer, with its exports marked.
struct ChainRun {
  std::unique_ptr<DescriptorChain> chain;
  std::unique_ptr<CompiledGraph> graph;
  DescriptorImages images;
  GpuGBuffer upload;
  UploadedImage sigmaMap;
};

/// The chain's exported channels, read back (interleaved floats).
struct ChainOutputs {
  std::vector<float> k, lambda, L, S, sigma;
};

/// Builds and compiles the chain of `p` on `gb` (poisoned) with k̂*, λ, L, S and σ exported;
/// `sigmaMap` (one channel, gb's size) is required with LodMode::Map. `exportLevels` also
/// exports every scale's S and, with LOD, the blend's tile mask (read them with readOutput).
Result<ChainRun> buildChain(const VulkanContext& ctx, const ref::GBuffer& gb, const DescriptorParams& p,
                            const ref::ImageD* sigmaMap = nullptr, bool exportLevels = false);

/// Records the chain once, waits, and reads every exported channel back.
Result<ChainOutputs> recordAndRead(const VulkanContext& ctx, ChainRun& run);

} // namespace ar::test
