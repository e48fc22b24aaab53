#pragma once

#include "tessera/appearance/Texture.hpp"

#include <algorithm>
#include <cmath>

namespace tessera {

// The two texel indices a bilinear lookup blends along one axis of `size` texels, and the weight of
// the second, for the continuous texel coordinate `s` (texel i has its center at i + 0.5).
struct TexelSpan {
    int first;
    int second;
    float weight;
};

// The span in its general form, for any s (NaN and infinities included): the floor and, for repeat,
// the index modulo size in double, so that a uv of 1e6 or -1e6 keeps its fraction (a float has no
// fraction left at 1e7 * size).
inline TexelSpan texelSpanGeneral(double s, int size, WrapMode wrap) {
    const double centered = s - 0.5;
    const double below = std::floor(centered);
    const auto weight = static_cast<float>(centered - below);
    if (wrap == WrapMode::clamp) {
        const double last = static_cast<double>(size - 1);
        return {static_cast<int>(std::clamp(below, 0.0, last)), static_cast<int>(std::clamp(below + 1.0, 0.0, last)),
                weight};
    }
    const double n = static_cast<double>(size);
    const double wrapped = below - n * std::floor(below / n);  // in [0, size)
    const int first = std::min(static_cast<int>(wrapped), size - 1);
    return {first, first + 1 == size ? 0 : first + 1, weight};
}

// Where texelSpan finds the floor in whole numbers: |s - 0.5| < 2^30, so that below + 1 stays an int.
constexpr double texelSpanWholeNumberRange = 1073741824.0;

// The span whose floor of s - 0.5 is the whole number `below` (|below| < 2^30) and whose second
// texel has `weight`: clamped to the edge texels, or wrapped modulo size, as texelSpanGeneral does
// with the same floor (the argument at texelSpan).
inline TexelSpan texelSpanOfFloor(int below, float weight, int size, WrapMode wrap) {
    if (wrap == WrapMode::clamp) {
        const int last = size - 1;
        return {std::clamp(below, 0, last), std::clamp(below + 1, 0, last), weight};
    }
    int first = 0;
    if ((size & (size - 1)) == 0) {
        first = below & (size - 1);
    } else {
        first = below % size;
        first += first < 0 ? size : 0;
    }
    return {first, first + 1 == size ? 0 : first + 1, weight};
}

// The same span bit for bit, in whole numbers where |s - 0.5| < 2^30 (every lookup but those a
// billion texels out): there the floor is the truncation toward zero, less one where it cut off a
// negative fraction, and it is exact, so the weight is the same double difference; and the
// general form's below - n floor(below / n) is exact as well (below / n = q + r / n with
// q <= 2^30 / n, whose spacing q 2^-52 is below half of 1 / n, so it never rounds up to q + 1;
// n q and the difference are integers under 2^53), which is the integer remainder r, here
// below & (size - 1) for a power-of-two size (two's complement: the non-negative remainder) and
// below % size, made non-negative, otherwise. No libm floor call and, for a power of two, no
// division (x86-64 without SSE4.1 has no floor instruction).
inline TexelSpan texelSpan(double s, int size, WrapMode wrap) {
    const double centered = s - 0.5;
    if (!(std::fabs(centered) < texelSpanWholeNumberRange)) {
        return texelSpanGeneral(s, size, wrap);  // far out, infinite or not a number
    }
    int below = static_cast<int>(centered);
    if (static_cast<double>(below) > centered) {
        --below;
    }
    return texelSpanOfFloor(below, static_cast<float>(centered - static_cast<double>(below)), size, wrap);
}

}  // namespace tessera
