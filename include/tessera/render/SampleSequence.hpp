#pragma once

#include <glm/vec2.hpp>

#include <cstdint>

namespace tessera {

// One pixel's progressive sample sequence: the first two dimensions of the Sobol sequence (the
// (0, 2)-sequence in base 2: van der Corput's radical inverse and the Pascal matrix), each
// dimension Owen-scrambled with its own seed by Burley's hash (Burley 2020, "Practical Hash-based
// Owen Scrambling", JCGT 9(4): the Laine-Karras permutation on the bit-reversed value). Owen
// scrambling keeps the net property, so every block of 2^k samples that starts at a multiple of
// 2^k (each prefix of 2^k samples among them) is a (0, 2)-net: each of the pixel's elementary
// intervals of area 2^-k (2^a x 2^b cells, a + b = k) holds exactly one of its samples; a block of
// 4^m so holds one sample in each cell of the 2^m x 2^m grid, as a jittered grid does, and each
// sample alone is uniform over the pixel. Adaptive sampling can so double a pixel's samples a
// round and stay stratified.
class SampleSequence {
public:
    // The sequence of pixel (x, y) of an image of seed `sceneSeed`, its scrambles drawn from the
    // pixel's generator (Random::forPixel): the same pixel always gets the same sequence.
    SampleSequence(std::uint64_t sceneSeed, int x, int y);
    SampleSequence() = default;

    // Sample `index`, in the pixel's own units, [0, 1) x [0, 1): the top 24 bits of each scrambled
    // coordinate, so that each is exactly representable as a float and < 1.
    glm::vec2 sample(std::uint32_t index) const;

private:
    std::uint32_t scrambleX_ = 0;
    std::uint32_t scrambleY_ = 0;
};

}  // namespace tessera
