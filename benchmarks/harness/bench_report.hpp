#pragma once
/// @file bench_report.hpp
/// The outputs of ar-bench: one JSON document with every figure (for machines) and Markdown
/// tables (for docs/PERFORMANCE.md and people).

#include <string>
#include <vector>

#include "benchmarks/harness/bench_run.hpp"

namespace ar::bench {

/// A row that could not be measured, with the reason (a missing mesh file, ...).
struct SkippedRow {
  std::string what;
  std::string reason;
};

/// The start of a fresh process (ar-bench --start): the context, the default scene's
/// preparation, the frame graph and its first frame, run twice in child processes with a
/// private Mesa shader cache and pipeline cache, first empty (cold), then as the first run
/// left them (warm).
struct StartResult {
  uint32_t width = 0, height = 0;
  double coldSetupMs = 0, coldFirstFrameMs = 0;  ///< setup: context, mesh, graph compilation
  double warmSetupMs = 0, warmFirstFrameMs = 0;
  double coldProcessMs = 0, warmProcessMs = 0;   ///< the child process, start to exit
  uint64_t shaderCacheBytes = 0;                  ///< what the cold run left in the caches
};

/// The frame dumper's stages (ar-bench --dump): ar-dump run as a child on the default scene
/// with every style and channel, its summary lines parsed. Per frame, ms.
struct DumpResult {
  uint32_t width = 0, height = 0, frames = 0;
  double wallMs = 0, graphGpuMs = 0, renderMs = 0, readbackMs = 0, waitMs = 0, pngMs = 0, exrMs = 0;
  /// Frames 2..N: from the first frame's files to the last's, and their graph timestamps
  /// (what each frame of a long run costs; 0 with fewer than 2 frames).
  double steadyWallMs = 0, steadyGpuMs = 0;
};

/// A whole run: how it was invoked, where, and what it measured.
struct BenchReport {
  std::string command;   ///< the command line, as typed
  std::string date;      ///< UTC, ISO 8601
  std::string preset;    ///< "quick", "full" or "custom"
  RunSettings settings;
  MachineInfo machine;
  std::vector<FrameResult> frames;
  std::vector<PairedResult> paired;  ///< empty unless measured (--paired)
  std::vector<CurvatureResult> curvature;
  std::vector<SkippedRow> skipped;
  std::vector<StartResult> start;  ///< empty unless measured
  std::vector<DumpResult> dump;    ///< empty unless measured
  double totalSeconds = 0.0;
};

/// The JSON document (UTF-8, two-space indentation). Times in milliseconds.
std::string toJson(const BenchReport& report);
/// The Markdown report: a header with machine and command, the frame table, the per-stage
/// table and the curvature table.
std::string toMarkdown(const BenchReport& report);

} // namespace ar::bench
