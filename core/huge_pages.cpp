#include "core/huge_pages.h"

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>

namespace granary {

void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    auto* first = static_cast<std::byte*>(data);
    const auto address = reinterpret_cast<std::uintptr_t>(first);
    const std::size_t head = (kHuge - address % kHuge) % kHuge;  // to the first 2 MiB boundary
    if (bytes <= head) {
        return;
    }
    const std::size_t whole = (bytes - head) / kHuge * kHuge;
    if (whole > 0) {
        (void)::madvise(first + head, whole, MADV_HUGEPAGE);
    }
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace granary
