#pragma once

#include <cstddef>
#include <new>

namespace tessera {

// A std::allocator that aligns every allocation to `Alignment` bytes, for arrays whose elements are
// meant to share cache lines in a fixed way (the tree's sibling nodes).
template <class T, std::size_t Alignment>
struct AlignedAllocator {
    using value_type = T;
    template <class U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment>;
    };

    AlignedAllocator() = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U, Alignment>&) {}

    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(Alignment)));
    }
    void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(Alignment)); }

    template <class U>
    bool operator==(const AlignedAllocator<U, Alignment>&) const { return true; }
    template <class U>
    bool operator!=(const AlignedAllocator<U, Alignment>&) const { return false; }
};

}  // namespace tessera
