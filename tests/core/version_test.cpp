// SPDX-License-Identifier: BSD-3-Clause
#include <string>

#include <gtest/gtest.h>

#include <ctrlkit/version.hpp>

TEST(Version, MatchesCMakeProjectVersion) {
  const std::string header = std::to_string(CTRLKIT_VERSION_MAJOR) + "." + std::to_string(CTRLKIT_VERSION_MINOR) +
                             "." + std::to_string(CTRLKIT_VERSION_PATCH);
  EXPECT_EQ(header, CTRLKIT_PROJECT_VERSION);
}
