// Entry point of ar_tests. GPU tests install their validation-message check through
// tests/support/gpu_fixture.hpp; nothing else is global.
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
