#pragma once
// The first exception thrown by a stage of a TBB pipeline, held until the pipeline has drained.
//
// A stage that lets an exception escape cancels the pipeline's task group, and with it every
// parallel loop nested in the tokens still in flight: those loops return after some of their
// iterations, leaving the other stages' work (a chunk's row map, the blocks of a chunk being
// committed) half done, to be used as if whole. Stages run through PipelineFailure instead:
// once one has failed, the read stage stops and the others pass their tokens on untouched, and
// the work already running finishes whole before the exception is thrown again.

#include <atomic>
#include <exception>
#include <mutex>

namespace granary {

class PipelineFailure {
  public:
    /// Runs f, holding what it throws (the first failure of any stage is the one kept).
    template <typename F>
    void run(F&& f) noexcept {
        try {
            f();
        } catch (...) {
            hold(std::current_exception());
        }
    }

    /// Whether a stage has failed: the stages still to run skip their work.
    [[nodiscard]] bool failed() const { return failed_.load(std::memory_order_acquire); }

    /// Throws the held exception, if any; call once the pipeline has returned.
    void rethrow() const;

  private:
    void hold(std::exception_ptr e) noexcept;

    std::mutex mutex_;
    std::exception_ptr first_;
    std::atomic<bool> failed_{false};
};

}  // namespace granary
