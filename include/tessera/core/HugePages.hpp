#pragma once

#include <cstddef>

namespace tessera {

// The size of a transparent huge page on x86-64 Linux (one page-middle-directory entry's span).
constexpr std::size_t hugePageBytes = std::size_t(2) << 20;

// Asks the kernel to back the whole huge pages inside [data, data + bytes) with transparent huge
// pages, for the large arrays a tree build writes once. Linux honours it where
// /sys/kernel/mm/transparent_hugepage/enabled says "madvise" or "always"; elsewhere, and for a range
// that holds no whole huge page, it does nothing. A hint only: contents and addresses never change.
// Every first touch of a page is a fault (on a virtual machine, an exit to the host); a huge page
// is one fault where 4 KiB pages are 512 ("The builder's fifth step" in docs/performance.md).
void adviseHugePages(void* data, std::size_t bytes);

// Reserves room for `count` elements in `array` (a std::vector, of any allocator) and advises that
// room onto huge pages before anything touches it.
template <class Array>
void reserveOnHugePages(Array& array, std::size_t count) {
    array.reserve(count);
    adviseHugePages(array.data(), array.capacity() * sizeof(typename Array::value_type));
}

// `bytes` of untouched memory from operator new, for a buffer that is written once in pieces (a
// rendered image): from one huge page up, it starts on a huge page boundary and is rounded up to
// whole huge pages, all of them advised, so that its first touches are one fault per 2 MiB and
// none per 4 KiB, its last, partly used page included (docs/performance.md, "The cost of a miss,
// third step"). Smaller buffers are plain operator new. Release it with releaseHugePageBuffer and
// the same `bytes`.
void* allocateHugePageBuffer(std::size_t bytes);
void releaseHugePageBuffer(void* data, std::size_t bytes) noexcept;

}  // namespace tessera
