// Memory advice for large vectors. Scratch vectors (atlas owner maps, fill
// state: tens of MB) backed by transparent huge pages where Linux offers them: faulting such buffers in 4 KiB
// pages cost more than the work done in them (about 10x for the atlas raster,
// measured on this project's VM). Advice only; ignored where unsupported.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace vktex {

// Clears `v` and reserves room for n elements, advising huge pages for them.
template <class T>
void reserveHugePages(std::vector<T>& v, size_t n) {
    v.clear();
    v.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr uintptr_t kPage = 4096;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(v.data()) + kPage - 1) & ~(kPage - 1);
    const uintptr_t end = reinterpret_cast<uintptr_t>(v.data() + n) & ~(kPage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

// The same, then n value-initialized elements.
template <class T>
void assignZerosHugePages(std::vector<T>& v, size_t n) {
    reserveHugePages(v, n);
    v.assign(n, T(0));
}

// Gives the whole pages inside [begin, end) back to the system, for memory
// that will never be read again but stays allocated (its owner frees it
// later): a list consumed front to back while its successor fills. The pages
// at either edge, which the allocator's bookkeeping may share, are kept.
// Advice only; ignored where unsupported.
inline void releasePages(const void* begin, const void* end) {
#if defined(__linux__) && defined(MADV_DONTNEED)
    constexpr uintptr_t kPage = 4096;
    const uintptr_t first = (reinterpret_cast<uintptr_t>(begin) + kPage - 1) & ~(kPage - 1);
    const uintptr_t last = reinterpret_cast<uintptr_t>(end) & ~(kPage - 1);
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_DONTNEED);
#else
    (void)begin;
    (void)end;
#endif
}

}  // namespace vktex
