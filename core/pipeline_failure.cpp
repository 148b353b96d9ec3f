#include "core/pipeline_failure.h"

namespace granary {

void PipelineFailure::hold(std::exception_ptr e) noexcept {
    std::lock_guard lock(mutex_);
    if (!first_) {
        first_ = std::move(e);
    }
    failed_.store(true, std::memory_order_release);
}

void PipelineFailure::rethrow() const {
    if (failed()) {
        std::rethrow_exception(first_);
    }
}

}  // namespace granary
