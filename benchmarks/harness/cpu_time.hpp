#pragma once
/// @file cpu_time.hpp
/// The process's CPU time so far, split into user and kernel time (getrusage, every thread):
/// around a timed call, the kernel share shows what page faults cost it. On this project's
/// test VMs that share is large and varies from minute to minute (docs/PERFORMANCE.md,
/// "Curvature precompute on the CPU").

#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <string>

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

/// The machine's CPU time in clock ticks, every CPU (the `cpu` line of /proc/stat): `steal` is
/// the time the hypervisor ran something else while a vCPU wanted to run. On the test VMs it
/// is what makes two threads worth less than two cores in some minutes (27.6% of a 2-thread
/// compute loop's time once, docs/PERFORMANCE.md): read beside a thread-scaling figure.
struct MachineTicks {
  unsigned long long steal = 0, total = 0;  ///< both 0 when unknown
};

/// Parses a /proc/stat `cpu` line: user nice system idle iowait irq softirq steal [guest
/// guest_nice] (guest time is already inside user). Zeros when it is not one.
inline MachineTicks parseCpuLine(const std::string& line) {
  if (line.rfind("cpu ", 0) != 0) return {};
  unsigned long long v[8] = {};
  const char* p = line.c_str() + 4;
  for (int i = 0; i < 8; ++i) {
    char* end = nullptr;
    v[i] = std::strtoull(p, &end, 10);
    if (end == p) return {};
    p = end;
  }
  MachineTicks t;
  t.steal = v[7];
  for (unsigned long long x : v) t.total += x;
  return t;
}

/// The machine's ticks so far; zeros where /proc/stat cannot be read.
inline MachineTicks machineTicks() {
  std::FILE* f = std::fopen("/proc/stat", "r");
  if (!f) return {};
  char buf[512];
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  return ok ? parseCpuLine(buf) : MachineTicks{};
}

} // namespace ar::bench
