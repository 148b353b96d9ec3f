#pragma once
// When a test may skip. Tests skip, naming why, where something they need is missing on this
// machine (the EnSight samples, an OpenGL 4.5 context). In CI nothing may be missing: there
// GRANARY_REQUIRE_ALL=1 (set by .ci/run) turns every such skip into a failure with the same
// reason, so that a skip can never hide a test that did not run. tests/tools/cli_test.sh applies
// the same rule to its own skips.

#include <gtest/gtest.h>

#include <cstdlib>
#include <string_view>

namespace granary::testing {

/// Whether GRANARY_REQUIRE_ALL=1: every test must run, none may skip.
inline bool every_test_required() {
    const char* value = std::getenv("GRANARY_REQUIRE_ALL");
    return value != nullptr && std::string_view(value) == "1";
}

}  // namespace granary::testing

/// Skips the running test for `reason` (text gtest can stream), or fails it for the same reason
/// when GRANARY_REQUIRE_ALL=1. Like GTEST_SKIP it returns from the calling function (SetUp or the
/// test body), so it may only be used where GTEST_SKIP may.
#define GRANARY_SKIP_UNLESS_REQUIRED(reason)                                                     \
    do {                                                                                         \
        if (::granary::testing::every_test_required()) {                                         \
            GTEST_FAIL() << "GRANARY_REQUIRE_ALL=1 forbids skipping, and this test would skip: " \
                         << (reason);                                                            \
        }                                                                                        \
        GTEST_SKIP() << (reason);                                                                \
    } while (false)
