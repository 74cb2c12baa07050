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

/// A whole run: how it was invoked, where, and what it measured.
struct BenchReport {
  std::string command;   ///< the command line, as typed
  std::string date;      ///< UTC, ISO 8601
  std::string preset;    ///< "quick", "full" or "custom"
  RunSettings settings;
  MachineInfo machine;
  std::vector<FrameResult> frames;
  std::vector<CurvatureResult> curvature;
  std::vector<SkippedRow> skipped;
  double totalSeconds = 0.0;
};

/// The JSON document (UTF-8, two-space indentation). Times in milliseconds.
std::string toJson(const BenchReport& report);
/// The Markdown report: a header with machine and command, the frame table, the per-stage
/// table and the curvature table.
std::string toMarkdown(const BenchReport& report);

} // namespace ar::bench
