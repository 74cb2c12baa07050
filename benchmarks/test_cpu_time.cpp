// The /proc/stat reading beside the thread-scaling figures (cpu_time.hpp).
#include <gtest/gtest.h>

#include "benchmarks/harness/cpu_time.hpp"

namespace ar::bench {
namespace {

TEST(MachineTicks, ParsesTheCpuLineWithItsStealColumn) {
  // user nice system idle iowait irq softirq steal guest guest_nice (Linux 6.18's layout)
  const MachineTicks t = parseCpuLine("cpu  8494416 111453 1125101 4399073 15250 0 3711 122865 0 0\n");
  EXPECT_EQ(t.steal, 122865u);
  EXPECT_EQ(t.total, 8494416u + 111453u + 1125101u + 4399073u + 15250u + 0u + 3711u + 122865u);
  // A kernel without the guest columns still has the eight.
  EXPECT_EQ(parseCpuLine("cpu 1 2 3 4 5 6 7 8").total, 36u);
  EXPECT_EQ(parseCpuLine("cpu 1 2 3 4 5 6 7 8").steal, 8u);
}

TEST(MachineTicks, RefusesWhatIsNotTheCpuLine) {
  EXPECT_EQ(parseCpuLine("cpu0 1 2 3 4 5 6 7 8").total, 0u);  // a single CPU's line
  EXPECT_EQ(parseCpuLine("cpu 1 2 3").total, 0u);              // too few columns
  EXPECT_EQ(parseCpuLine("intr 1 2 3 4 5 6 7 8").total, 0u);
  EXPECT_EQ(parseCpuLine("").total, 0u);
}

TEST(MachineTicks, ReadsThisMachinesCounters) {
  const MachineTicks a = machineTicks();
  if (a.total == 0) GTEST_SKIP() << "/proc/stat not readable here";
  EXPECT_LE(a.steal, a.total);
  volatile double x = 1.0;
  for (int i = 0; i < 20000000; ++i) x = x * 1.0000001;  // some ticks pass
  EXPECT_GE(machineTicks().total, a.total);
}

} // namespace
} // namespace ar::bench
