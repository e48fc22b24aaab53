// The ray kernel in AVX2: an 8-wide tree and blocks of eight triangles in 256-bit registers. Only
// this file's own functions are compiled for AVX2 (the target pragma comes after every include, so
// no inline function of the standard library, GLM or tessera's headers gets an AVX2 copy that the
// linker could hand to the baseline code); they run only where bestIsa() is Isa::avx2.

#include "tessera/geometry/WideKernel.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

namespace tessera {

namespace avx2 {

#include "Lanes256.inl"

// Packets test W rays to a register, in the tree's lanes.
using PacketLanes = Lanes;

#include "WideKernel.inl"

}  // namespace avx2

namespace kernel {

namespace compiled = avx2;

#include "WideKernelEntryPoints.inl"

}  // namespace kernel

}  // namespace tessera

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
