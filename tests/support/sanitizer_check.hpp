#pragma once
// Tools run by the tests keep their stderr; under `make test-sanitize` (ASan + UBSan, exit
// code 86 on a report) a report there must fail the test even when the run was expected to
// fail for another reason.
#include <gtest/gtest.h>

#include <string>

inline void expectNoSanitizerReport(const std::string& stderrText, int exitCode) {
  EXPECT_NE(exitCode, 86) << "sanitizer exit code:\n" << stderrText;
  for (const char* marker : {"AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer", "runtime error:"})
    EXPECT_EQ(stderrText.find(marker), std::string::npos) << "sanitizer report (" << marker << "):\n" << stderrText;
}
