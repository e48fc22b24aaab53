// The ray kernel in SSE2, which every x86-64 CPU has: a 4-wide tree and blocks of four triangles.

#include "tessera/geometry/WideKernel.hpp"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

namespace tessera {

namespace sse2 {

struct Lanes {
    static constexpr int width = 4;
    using F = __m128;
    using M = F;  // a comparison's lanes: all bits set where true
    static F load(const float* p) { return _mm_load_ps(p); }
    static F loadu(const float* p) { return _mm_loadu_ps(p); }
    static void store(float* p, F a) { _mm_store_ps(p, a); }
    static F set1(float a) { return _mm_set1_ps(a); }
    static F zero() { return _mm_setzero_ps(); }
    static F add(F a, F b) { return _mm_add_ps(a, b); }
    static F sub(F a, F b) { return _mm_sub_ps(a, b); }
    static F mul(F a, F b) { return _mm_mul_ps(a, b); }
    static F div(F a, F b) { return _mm_div_ps(a, b); }
    static F min(F a, F b) { return _mm_min_ps(a, b); }
    static F max(F a, F b) { return _mm_max_ps(a, b); }
    static F and_(F a, F b) { return _mm_and_ps(a, b); }
    static F or_(F a, F b) { return _mm_or_ps(a, b); }
    static F andnot(F a, F b) { return _mm_andnot_ps(a, b); }  // ~a & b
    static F lt(F a, F b) { return _mm_cmplt_ps(a, b); }
    static F le(F a, F b) { return _mm_cmple_ps(a, b); }
    static F gt(F a, F b) { return _mm_cmpgt_ps(a, b); }
    static F ge(F a, F b) { return _mm_cmpge_ps(a, b); }
    static F eq(F a, F b) { return _mm_cmpeq_ps(a, b); }
    static int mask(F a) { return _mm_movemask_ps(a); }
    static F signBits(F a) { return _mm_castsi128_ps(_mm_srai_epi32(_mm_castps_si128(a), 31)); }  // all bits where a's sign bit is set
    static F select(F mask, F a, F b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }  // mask ? a : b
    static M signMask(F a) { return signBits(a); }
    static float leastLane(F a) {
        const F pairs = _mm_min_ps(a, _mm_shuffle_ps(a, a, _MM_SHUFFLE(1, 0, 3, 2)));
        return _mm_cvtss_f32(_mm_min_ps(pairs, _mm_shuffle_ps(pairs, pairs, _MM_SHUFFLE(2, 3, 0, 1))));
    }
};

// Packets test W rays to a register, in the tree's lanes.
using PacketLanes = Lanes;

#include "WideKernel.inl"

}  // namespace sse2

namespace kernel {

namespace compiled = sse2;

#include "WideKernelEntryPoints.inl"

}  // namespace kernel

}  // namespace tessera
