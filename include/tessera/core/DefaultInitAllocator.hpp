#pragma once

#include "tessera/core/AlignedAllocator.hpp"

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace tessera {

// AlignedAllocator whose construction without arguments default-initialises: resize() and
// emplace_back() leave trivial elements unwritten, where std::allocator value-initialises them
// (zeroes them). For arrays that a build fills completely afterwards, often on several threads, so
// that each page is first touched by the thread that writes it, once. The contract is the user's:
// every element a resize() adds must be written before anything reads it. Construction with
// arguments (push_back, assign, insert) is std::allocator's.
template <class T, std::size_t Alignment>
struct DefaultInitAllocator : AlignedAllocator<T, Alignment> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U, Alignment>;
    };

    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U, Alignment>&) {}

    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    template <class U>
    bool operator==(const DefaultInitAllocator<U, Alignment>&) const { return true; }
    template <class U>
    bool operator!=(const DefaultInitAllocator<U, Alignment>&) const { return false; }
};

}  // namespace tessera
