#pragma once
// Counts the values a test finds wrong, reports the first five in full and the total at the end,
// so that a test over millions of values names what went wrong without flooding the log.

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <utility>

namespace granary::testing {

class Mismatches {
  public:
    explicit Mismatches(std::string where) : where_(std::move(where)) {}
    ~Mismatches() { EXPECT_EQ(count_, 0u) << where_ << ": " << count_ << " mismatches"; }
    Mismatches(const Mismatches&) = delete;
    Mismatches& operator=(const Mismatches&) = delete;

    /// Counts a mismatch unless `ok`; the first five are reported with `what`.
    void check(bool ok, const std::string& what) {
        if (!ok && count_++ < 5) {
            ADD_FAILURE() << where_ << ": " << what;
        }
    }
    [[nodiscard]] std::size_t count() const { return count_; }

  private:
    std::string where_;
    std::size_t count_ = 0;
};

}  // namespace granary::testing
