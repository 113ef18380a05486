#pragma once
// Test support shared by every test file: pi, substring search and its check.
#include <string>

#include <gtest/gtest.h>
#include "fitbench/constants.h"

namespace fitbench::testing_support {

using fitbench::kPi;

// True when `part` occurs in `text`.
inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// EXPECT_CONTAINS(text, part): a non-fatal check that `part` occurs in `text`, printing both if not.
#define EXPECT_CONTAINS(haystack, needle)                                                                      \
  EXPECT_TRUE(::fitbench::testing_support::contains((haystack), (needle))) << "expected to find\n  [" << (needle) \
                                                                           << "]\nin\n  [" << (haystack) << "]"

}  // namespace fitbench::testing_support
