#include "tessera/geometry/HugePages.hpp"

#include <cstdint>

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

}  // namespace tessera
