#include "tessera/render/SampleSequence.hpp"

#include "tessera/core/Random.hpp"

namespace tessera {

namespace {

std::uint32_t reverseBits(std::uint32_t x) {
    x = ((x >> 1u) & 0x55555555u) | ((x & 0x55555555u) << 1u);
    x = ((x >> 2u) & 0x33333333u) | ((x & 0x33333333u) << 2u);
    x = ((x >> 4u) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4u);
    x = ((x >> 8u) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8u);
    return (x >> 16u) | (x << 16u);
}

// Burley 2020's hash, after Laine and Karras's permutation (constants as Burley publishes them): each step, an
// addition or x ^= x * (an even constant), changes bit k by a function of bits below k alone, so
// applied to the bit-reversed value it flips each digit by a function of the digits above it: a
// nested (Owen) scramble, which maps each elementary interval onto one of the same size.
// `reversed` is the coordinate's bits reversed (its digits, most significant at bit 0); the
// scrambled coordinate comes back in the ordinary order. Burley scrambles reverseBits(coordinate)
// and reverses the result: taking the reversed value itself saves a reversal, and both dimensions
// below have their reversed values at hand without one.
std::uint32_t owenScrambleReversed(std::uint32_t reversed, std::uint32_t seed) {
    std::uint32_t x = reversed + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverseBits(x);
}

// The second Sobol dimension (Sobol' 1967, the primitive polynomial x + 1 with m_1 = 1), bit-reversed:
// the index's bits times the Pascal matrix mod 2, whose columns are the direction numbers v_0 = 2^31,
// v_k = v_(k-1) ^ (v_(k-1) >> 1), here reversed, r_k = reverseBits(v_k): r_0 = 1, r_k = r_(k-1) ^
// (r_(k-1) << 1). Without a branch on each bit (an index's bits are as good as random).
std::uint32_t sobolSecondReversed(std::uint32_t index) {
    std::uint32_t value = 0;
    for (std::uint32_t direction = 1u; index != 0; index >>= 1u, direction ^= direction << 1u) {
        value ^= direction & (0u - (index & 1u));
    }
    return value;
}

float unitFloat(std::uint32_t bits) { return static_cast<float>(bits >> 8u) * 0x1p-24f; }

}  // namespace

SampleSequence::SampleSequence(std::uint64_t sceneSeed, int x, int y) {
    Random random = Random::forPixel(sceneSeed, x, y);
    scrambleX_ = random.nextUint32();
    scrambleY_ = random.nextUint32();
}

glm::vec2 SampleSequence::sample(std::uint32_t index) const {
    // The first dimension is van der Corput's radical inverse, reverseBits(index): its reversed
    // value is the index itself.
    return {unitFloat(owenScrambleReversed(index, scrambleX_)), unitFloat(owenScrambleReversed(sobolSecondReversed(index), scrambleY_))};
}

}  // namespace tessera
