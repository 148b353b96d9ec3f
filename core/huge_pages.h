#pragma once
// Large arrays backed by 2 MiB pages. The first touch of a page costs a fault; on the virtual
// machines we measured, a fault per 4 KiB page fills fresh memory at 0.3 GB/s, a tenth of
// copying it, and a conversion spent a third of its time there. The kernel (transparent huge
// pages in "madvise" mode, the common default) backs a range with 2 MiB pages when asked to
// before the range is touched.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace granary {

/// Arrays at least this large are worth the advice.
inline constexpr std::size_t kHugePageAdviceBytes = std::size_t{4} << 20;

/// Asks the kernel to back the 2 MiB-aligned pages within [data, data + bytes) with huge pages.
/// Advice only: ignored where the kernel cannot or will not.
void advise_huge_pages(void* data, std::size_t bytes);

/// v.resize(n), except that a large array that must grow is first reserved and advised, so that
/// resize() touches huge pages.
template <typename T>
void resize_large(std::vector<T>& v, std::size_t n) {
    if (n > v.capacity() && n * sizeof(T) >= kHugePageAdviceBytes) {
        v.reserve(n);
        advise_huge_pages(v.data(), n * sizeof(T));
    }
    v.resize(n);
}

/// v.assign(n, value) the same way.
template <typename T>
void assign_large(std::vector<T>& v, std::size_t n, const T& value) {
    resize_large(v, n);
    std::fill(v.begin(), v.end(), value);
}

}  // namespace granary
