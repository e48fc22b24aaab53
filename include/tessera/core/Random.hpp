#pragma once

#include <cstdint>

namespace tessera {

// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically Good Algorithms
// for Random Number Generation", pcg-random.org): 64-bit state, 32-bit output, a stream per sequence.
// Each pixel gets its own generator seeded from (scene seed, pixel), so an image does not depend on
// which thread renders which tile.
class Random {
public:
    // A placeholder (state 0, stream 1) for an array of generators each then assigned forPixel().
    Random() = default;

    Random(std::uint64_t seed, std::uint64_t sequence) {
        increment_ = (sequence << 1u) | 1u;
        nextUint32();
        state_ += seed;
        nextUint32();
    }

    std::uint32_t nextUint32() {
        const std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + increment_;
        const auto xorShifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rotation = static_cast<std::uint32_t>(old >> 59u);
        return (xorShifted >> rotation) | (xorShifted << ((-rotation) & 31u));
    }

    // Uniform in [0, 1): the top 24 bits, so every value is exactly representable and < 1.
    float nextFloat() { return static_cast<float>(nextUint32() >> 8) * 0x1p-24f; }

    // The generator of one pixel.
    static Random forPixel(std::uint64_t sceneSeed, int x, int y) {
        const std::uint64_t pixel = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 32) |
                                    static_cast<std::uint32_t>(x);
        return Random(mix(sceneSeed ^ mix(pixel)), pixel);
    }

private:
    // SplitMix64 finalizer (Steele, Lea, Flood 2014): decorrelates nearby seeds.
    static std::uint64_t mix(std::uint64_t z) {
        z += 0x9e3779b97f4a7c15ULL;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }

    std::uint64_t state_ = 0;
    std::uint64_t increment_ = 1;
};

}  // namespace tessera
