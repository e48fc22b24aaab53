// The ray kernel in AVX-512 (F, VL, DQ): the 8-wide tree and blocks of eight triangles of the AVX2
// kernel, compiled for AVX-512VL (the EVEX forms, 32 vector registers, comparisons into mask
// registers where the compiler finds them), and packets whose rays are tested sixteen to a 512-bit
// register, so that a 4 x 4 camera tile is one register where AVX2 needs two. Only this file's own
// functions are compiled for AVX-512 (the target pragma comes after every include, as in
// WideKernelAvx2.cpp); they run only where supportedIsas() lists Isa::avx512. Enabling AVX-512F
// enables FMA too, which g++ and clang would use to fuse a product into a sum: CMakeLists.txt
// compiles this file with -ffp-contract=off, so that every lane keeps the scalar code's roundings
// (the tests compare the bits).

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
#pragma clang attribute push(__attribute__((target("avx512f,avx512vl,avx512dq"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq")
// g++ 12 warns that the AVX-512 intrinsics' own _mm512_undefined_ps() "may be used uninitialized"
// (GCC bug 105593, fixed in g++ 13): a false alarm inside the compiler's header, silenced here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace tessera {

namespace avx512 {

// The single ray's lanes: AVX2's, here compiled for AVX-512VL.
#include "Lanes256.inl"

// A packet's rays sixteen to a register. Comparisons give a mask register (vcmpps into k), which
// selects by vblendmps; vminps and vmaxps return their second operand on NaN, as minps and maxps.
struct PacketLanes {
    static constexpr int width = 16;
    using F = __m512;
    using M = __mmask16;
    static F load(const float* p) { return _mm512_load_ps(p); }
    static void store(float* p, F a) { _mm512_store_ps(p, a); }
    static F set1(float a) { return _mm512_set1_ps(a); }
    static F zero() { return _mm512_setzero_ps(); }
    static F add(F a, F b) { return _mm512_add_ps(a, b); }
    static F sub(F a, F b) { return _mm512_sub_ps(a, b); }
    static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
    static F div(F a, F b) { return _mm512_div_ps(a, b); }
    static F min(F a, F b) { return _mm512_min_ps(a, b); }
    static F max(F a, F b) { return _mm512_max_ps(a, b); }
    static M lt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
    static M le(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
    static M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
    static M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
    static M eq(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
    static M and_(M a, M b) { return _kand_mask16(a, b); }
    static M or_(M a, M b) { return _kor_mask16(a, b); }
    static M andnot(M a, M b) { return _kandn_mask16(a, b); }  // ~a & b
    static int mask(M m) { return static_cast<int>(m); }
    static F select(M m, F a, F b) { return _mm512_mask_blend_ps(m, b, a); }  // m ? a : b
    static M signMask(F a) { return _mm512_movepi32_mask(_mm512_castps_si512(a)); }  // vpmovd2m
    static float leastLane(F a) { return _mm512_reduce_min_ps(a); }
};

#include "WideKernel.inl"

}  // namespace avx512

namespace kernel {

namespace avx512 {

namespace compiled = ::tessera::avx512;

#include "WideKernelEntryPoints.inl"

}  // namespace avx512

}  // namespace kernel

}  // namespace tessera

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif
