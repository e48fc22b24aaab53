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
std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed) {
    x = reverseBits(x);
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverseBits(x);
}

// The second Sobol dimension (Sobol' 1967, the primitive polynomial x + 1 with m_1 = 1): the
// index's bits times the Pascal matrix mod 2, whose columns are the direction numbers v_0 = 2^31,
// v_k = v_(k-1) ^ (v_(k-1) >> 1).
std::uint32_t sobolSecond(std::uint32_t index) {
    std::uint32_t value = 0;
    for (std::uint32_t direction = 0x80000000u; index != 0; index >>= 1u, direction ^= direction >> 1u) {
        if ((index & 1u) != 0) {
            value ^= direction;
        }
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
    return {unitFloat(owenScramble(reverseBits(index), scrambleX_)), unitFloat(owenScramble(sobolSecond(index), scrambleY_))};
}

}  // namespace tessera
