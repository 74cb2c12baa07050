#pragma once
/// @file cpu_time.hpp
/// The process's CPU time so far, split into user and kernel time (getrusage, every thread):
/// around a timed call, the kernel share shows what page faults cost it. On this project's
/// test VMs that share is large and varies from minute to minute (docs/PERFORMANCE.md,
/// "Curvature precompute on the CPU").

#include <sys/resource.h>

namespace ar::bench {

struct CpuTimes {
  double userMs = 0.0, kernelMs = 0.0;
};

/// CPU time used by the process so far; zeros when getrusage fails.
inline CpuTimes processCpuTimes() {
  rusage u{};
  if (::getrusage(RUSAGE_SELF, &u) != 0) return {};
  auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) / 1e3; };
  return {ms(u.ru_utime), ms(u.ru_stime)};
}

/// The CPU time between two readings.
inline CpuTimes operator-(const CpuTimes& a, const CpuTimes& b) { return {a.userMs - b.userMs, a.kernelMs - b.kernelMs}; }

} // namespace ar::bench
