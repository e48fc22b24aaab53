// AVX2's operations on 256-bit registers of eight floats, the `Lanes` of WideKernel.inl for the
// 8-wide tree and blocks (8 children, 8 triangles). Included inside a namespace of its own by
// src/geometry/WideKernelAvx2.cpp and WideKernelAvx512.cpp, after their target pragmas, so that
// each compiles these functions for its own instruction set (AVX-512VL gives them the EVEX forms).
// The comparisons are the ordered, non-signalling ones (_CMP_*_OQ): false where either operand is
// NaN, as SSE's cmpltps and the scalar code's < are.
struct Lanes {
    static constexpr int width = 8;
    using F = __m256;
    using M = F;  // a comparison's lanes: all bits set where true
    static F load(const float* p) { return _mm256_load_ps(p); }
    static F loadu(const float* p) { return _mm256_loadu_ps(p); }
    static void store(float* p, F a) { _mm256_store_ps(p, a); }
    static F set1(float a) { return _mm256_set1_ps(a); }
    static F zero() { return _mm256_setzero_ps(); }
    static F add(F a, F b) { return _mm256_add_ps(a, b); }
    static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
    static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
    static F div(F a, F b) { return _mm256_div_ps(a, b); }
    static F min(F a, F b) { return _mm256_min_ps(a, b); }
    static F max(F a, F b) { return _mm256_max_ps(a, b); }
    static F and_(F a, F b) { return _mm256_and_ps(a, b); }
    static F or_(F a, F b) { return _mm256_or_ps(a, b); }
    static F andnot(F a, F b) { return _mm256_andnot_ps(a, b); }  // ~a & b
    static F lt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
    static F le(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
    static F gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
    static F ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
    static F eq(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
    static int mask(F a) { return _mm256_movemask_ps(a); }
    static F signBits(F a) { return _mm256_castsi256_ps(_mm256_srai_epi32(_mm256_castps_si256(a), 31)); }  // all bits where a's sign bit is set
    static F select(F mask, F a, F b) { return _mm256_blendv_ps(b, a, mask); }  // mask ? a : b (sign bit)
    static M signMask(F a) { return signBits(a); }
    static float leastLane(F a) {
        const __m128 halves = _mm_min_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
        const __m128 pairs = _mm_min_ps(halves, _mm_shuffle_ps(halves, halves, _MM_SHUFFLE(1, 0, 3, 2)));
        return _mm_cvtss_f32(_mm_min_ps(pairs, _mm_shuffle_ps(pairs, pairs, _MM_SHUFFLE(2, 3, 0, 1))));
    }
};
