// The texel span's whole-number fast path (TexelSpan.hpp): the same indices and weight, bit for bit,
// as the general form in double, for both wrap modes, sizes that are and are not powers of two, and
// coordinates at and around exact multiples of the size, negative ones, far ones (1e6 repeats) and
// both sides of the fast path's 2^30 limit.

#include "tessera/appearance/TexelSpan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

using namespace tessera;

namespace {

std::uint32_t bitsOf(float value) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

std::vector<double> coordinatesFor(int size) {
    const double n = static_cast<double>(size);
    std::vector<double> coordinates;
    // Every multiple of the size from -3n to 3n and the texel centers and edges around it.
    for (int k = -3; k <= 3; ++k) {
        for (const double offset : {-1.0, -0.5, -0.25, -1e-9, 0.0, 1e-9, 0.25, 0.5, 0.75, 1.0, 1.5}) {
            coordinates.push_back(k * n + offset);
        }
    }
    // A sweep across a few periods in steps that are not a fraction of a texel's.
    for (double s = -5.3 * n; s < 5.3 * n; s += 0.37) {
        coordinates.push_back(s);
    }
    // Far out: a uv of 1e6 and -1e6 repeats, and both sides of 2^30 (the fast path's limit).
    const double limit = 1073741824.0;
    for (const double far : {1e6 * n, -1e6 * n, 1e6 * n + 0.3, -1e6 * n - 0.7, limit - 0.5, limit + 0.5, limit + 0.49,
                             limit + 0.51, -limit + 0.5, -limit + 0.49, -limit + 0.51, 1e12 + 0.25, -1e12 - 0.25}) {
        coordinates.push_back(far);
    }
    return coordinates;
}

}  // namespace

TEST(TexelSpan, TheWholeNumberPathIsTheGeneralFormBitForBit) {
    int compared = 0;
    for (const WrapMode wrap : {WrapMode::repeat, WrapMode::clamp}) {
        for (const int size : {1, 2, 3, 7, 64, 255, 256, 1000, 4096}) {
            for (const double s : coordinatesFor(size)) {
                const TexelSpan fast = texelSpan(s, size, wrap);
                const TexelSpan general = texelSpanGeneral(s, size, wrap);
                ASSERT_EQ(fast.first, general.first) << "s " << s << " size " << size;
                ASSERT_EQ(fast.second, general.second) << "s " << s << " size " << size;
                ASSERT_EQ(bitsOf(fast.weight), bitsOf(general.weight)) << "s " << s << " size " << size;
                ASSERT_GE(fast.first, 0);
                ASSERT_LT(fast.first, size);
                ++compared;
            }
        }
    }
    EXPECT_GT(compared, 10000);
}

TEST(TexelSpan, RepeatWrapsNegativeCoordinatesToTheOtherEnd) {
    // s = 0.25 lies between the last texel's center (at -0.5, wrapped) and the first's (0.5).
    const TexelSpan span = texelSpan(0.25, 8, WrapMode::repeat);
    EXPECT_EQ(span.first, 7);
    EXPECT_EQ(span.second, 0);
    EXPECT_EQ(span.weight, 0.75f);
    const TexelSpan clamped = texelSpan(0.25, 8, WrapMode::clamp);
    EXPECT_EQ(clamped.first, 0);
    EXPECT_EQ(clamped.second, 0);
    // Not a power of two: -2.5 is 3 texels before texel 0's center, texel 4 of 7 exactly.
    const TexelSpan odd = texelSpan(-2.5, 7, WrapMode::repeat);
    EXPECT_EQ(odd.first, 4);
    EXPECT_EQ(odd.second, 5);
    EXPECT_EQ(odd.weight, 0.0f);
}
