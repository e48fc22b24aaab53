#include "tessera/core/HugePages.hpp"

#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tessera {

void adviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const auto begin = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t from = (begin + hugePageBytes - 1) / hugePageBytes * hugePageBytes;
    const std::uintptr_t to = (begin + bytes) / hugePageBytes * hugePageBytes;
    if (from < to) {
        // A refused hint (a kernel without transparent huge pages) leaves the pages as they were.
        madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
    }
#else
    (void)data;
    (void)bytes;
#endif
}

void* allocateHugePageBuffer(std::size_t bytes) {
    if (bytes < hugePageBytes) {
        return ::operator new(bytes);
    }
    const std::size_t rounded = (bytes + hugePageBytes - 1) / hugePageBytes * hugePageBytes;
    void* data = ::operator new(rounded, std::align_val_t(hugePageBytes));
    adviseHugePages(data, rounded);
    return data;
}

void releaseHugePageBuffer(void* data, std::size_t bytes) noexcept {
    if (bytes < hugePageBytes) {
        ::operator delete(data);
        return;
    }
    ::operator delete(data, std::align_val_t(hugePageBytes));
}

}  // namespace tessera
