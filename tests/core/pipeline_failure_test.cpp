#include "core/pipeline_failure.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace granary {
namespace {

constexpr int kIterations = 1000;

// Token 0's second stage runs a parallel loop; the first stage throws on token 1 while that
// loop is under way. Run through PipelineFailure, the loop finishes every iteration and the
// exception still reaches the caller.
TEST(PipelineFailure, AThrowingStageLetsTheOthersNestedLoopsFinishThenRethrows) {
    PipelineFailure failure;
    std::atomic<bool> loop_started{false};
    std::atomic<int> iterations{0};
    int next = 0;
    auto source = [&](tbb::flow_control& fc) -> int {
        if (next == 3 || failure.failed()) {
            fc.stop();
            return 0;
        }
        const int token = next++;
        failure.run([&] {
            if (token == 1) {
                while (!loop_started.load()) {
                    std::this_thread::yield();
                }
                throw std::runtime_error("step 1 is unreadable");
            }
        });
        if (failure.failed()) {
            fc.stop();
        }
        return token;
    };
    auto work = [&](int token) {
        if (failure.failed() && token != 0) {
            return;
        }
        failure.run([&] {
            tbb::parallel_for(0, kIterations, [&](int) {
                loop_started.store(true);
                std::this_thread::sleep_for(std::chrono::microseconds(200));
                iterations.fetch_add(1);
            });
        });
    };
    tbb::parallel_pipeline(
        2, tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order, source) &
               tbb::make_filter<int, void>(tbb::filter_mode::serial_in_order, work));
    EXPECT_TRUE(failure.failed());
    EXPECT_EQ(iterations.load(), kIterations);
    try {
        failure.rethrow();
        ADD_FAILURE() << "rethrow() did not throw";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "step 1 is unreadable");
    }
}

TEST(PipelineFailure, KeepsTheFirstFailureAndRethrowsNothingWithout) {
    PipelineFailure quiet;
    quiet.run([] {});
    EXPECT_FALSE(quiet.failed());
    EXPECT_NO_THROW(quiet.rethrow());

    PipelineFailure twice;
    twice.run([] { throw std::invalid_argument("first"); });
    twice.run([] { throw std::runtime_error("second"); });
    EXPECT_THROW(twice.rethrow(), std::invalid_argument);
}

}  // namespace
}  // namespace granary
