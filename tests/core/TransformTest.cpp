#include "tessera/core/Transform.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace tessera {
namespace {

std::array<std::uint32_t, 6> bitsOf(const Ray& ray) {
    const float values[6] = {ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y, ray.direction.z};
    std::array<std::uint32_t, 6> bits{};
    std::memcpy(bits.data(), values, sizeof values);
    return bits;
}

// A magnitude spread over 10^-6 .. 10^6, with either sign.
float spread(std::mt19937& random) {
    std::uniform_real_distribution<float> exponent(-6.0f, 6.0f);
    std::bernoulli_distribution negative(0.5);
    const float magnitude = std::pow(10.0f, exponent(random));
    return negative(random) ? -magnitude : magnitude;
}

// The transforms of scenes (translate, rotate, scale, each tiny to huge, mirrors among them), the
// identity, and general affine maps (shears) that no component form makes.
std::vector<Transform> someTransforms(std::mt19937& random) {
    std::uniform_real_distribution<float> angle(-180.0f, 180.0f);
    std::uniform_real_distribution<float> entry(-2.0f, 2.0f);
    std::vector<Transform> transforms{Transform(),
                                      Transform::fromComponents({0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, {2.0f, 2.0f, 2.0f}),
                                      Transform::fromComponents({-0.52f, 0.815f, -0.45f}, {90.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f})};
    for (int k = 0; k < 40; ++k) {
        const glm::vec3 translate(spread(random), spread(random), spread(random));
        const glm::vec3 rotate = k % 4 == 0 ? glm::vec3(0.0f) : glm::vec3(angle(random), angle(random), angle(random));
        const glm::vec3 scale(spread(random), spread(random), spread(random));
        transforms.push_back(Transform::fromComponents(translate, rotate, scale));
    }
    for (int k = 0; k < 10; ++k) {
        glm::mat4 m(1.0f);
        for (int column = 0; column < 3; ++column) {
            for (int row = 0; row < 3; ++row) {
                m[column][row] = (row == column ? 3.0f : 0.0f) + entry(random);
            }
            m[3][column] = spread(random);
        }
        transforms.emplace_back(m);
    }
    return transforms;
}

// World rays as the renderer makes them (unit directions from origins anywhere), and axis-aligned ones
// whose zero components, of either sign, make the sums' signed zeros matter.
Ray someRay(std::mt19937& random, int k) {
    std::normal_distribution<float> normal(0.0f, 1.0f);
    Ray ray;
    ray.origin = glm::vec3(spread(random), spread(random), spread(random));
    if (k % 7 == 3) {
        // Huge and tiny components (a subnormal among them), of either sign.
        const float sign = k % 2 == 0 ? 1.0f : -1.0f;
        ray.origin = glm::vec3(sign * 1e30f, -1e-40f, sign * 3e-30f);
        ray.direction = glm::vec3(-sign * 1e-30f, 1e30f, sign * 1e-40f);
    } else if (k % 5 == 0) {
        const float one = k % 2 == 0 ? 1.0f : -1.0f;
        const float zero = k % 3 == 0 ? 0.0f : -0.0f;
        ray.direction = k % 3 == 0 ? glm::vec3(zero, one, zero) : glm::vec3(zero, zero, one);
        ray.origin.x = zero;
    } else {
        ray.direction = glm::normalize(glm::vec3(normal(random), normal(random), normal(random)));
    }
    return ray;
}

// The array form gives every ray of a group of four lanes (4g to 4g + 3) that holds a bit of
// `lanes` the bits of toLocal of its ray alone, and leaves the other groups as they were: many
// random rays, lane masks and transforms (rotations, scales alone, tiny and huge scales and
// translations, mirrors, shears), so that any other order of the products and sums, a fused
// multiply-add, or a lane of the transposes in the wrong place shows as a differing bit.
TEST(TransformTest, ArrayFormGivesEachLaneTheBitsOfTheSingleRay) {
    std::mt19937 random(20261225u);
    std::uniform_int_distribution<std::uint64_t> anyMask;
    std::uniform_int_distribution<int> anyLane(0, 63);
    constexpr int lanes = 64;
    const Ray untouched{glm::vec3(7.0f, -7.0f, 7.0f), glm::vec3(0.5f, -0.5f, 0.5f)};
    int compared = 0;
    int leftAlone = 0;
    for (const Transform& transform : someTransforms(random)) {
        for (int round = 0; round < 8; ++round) {
            Ray world[lanes];
            for (int i = 0; i < lanes; ++i) {
                world[i] = someRay(random, round * lanes + i);
            }
            // All lanes; sparse masks (one or two lanes, so that most groups hold none); random ones.
            std::uint64_t mask = anyMask(random);
            if (round == 0) {
                mask = ~std::uint64_t{0};
            } else if (round < 4) {
                mask = (std::uint64_t{1} << anyLane(random)) | (round == 3 ? std::uint64_t{1} << anyLane(random) : 0);
            }
            Ray local[lanes];
            for (Ray& ray : local) {
                ray = untouched;
            }
            transform.toLocal(world, mask, local);
            for (int i = 0; i < lanes; ++i) {
                const bool inGroup = ((mask >> (i & ~3)) & 0xFu) != 0;
                ASSERT_EQ(bitsOf(local[i]), bitsOf(inGroup ? transform.toLocal(world[i]) : untouched))
                    << "lane " << i << (inGroup ? " (its group holds a lane of the mask)" : " (its group holds none)");
                compared += inGroup ? 1 : 0;
                leftAlone += inGroup ? 0 : 1;
            }
        }
    }
    EXPECT_GT(compared, 10000);
    EXPECT_GT(leftAlone, 1000);
}

// The identity leaves each ray as it is, -0 and non-finite coordinates included (the product with
// the identity matrix would turn -0 + 0 into +0 and 0 * inf into NaN), the whole group of four.
TEST(TransformTest, ArrayFormOfTheIdentityCopiesTheRays) {
    const float inf = std::numeric_limits<float>::infinity();
    Ray world[4] = {{glm::vec3(-0.0f, 1.0f, 2.0f), glm::vec3(-0.0f, 0.0f, -1.0f)},
                    {glm::vec3(inf, -inf, 0.0f), glm::vec3(1.0f, 0.0f, 0.0f)},
                    {glm::vec3(1e-38f, -1e38f, 3.0f), glm::vec3(0.0f, -1.0f, 0.0f)},
                    {glm::vec3(-1e-40f, -0.0f, -inf), glm::vec3(0.0f, 0.0f, -0.0f)}};
    Ray local[4];
    Transform().toLocal(world, 0b0100u, local);
    for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(bitsOf(local[i]), bitsOf(world[i])) << "ray " << i;
    }
}

std::array<std::uint32_t, 3> bitsOf(const glm::vec3& v) {
    const float values[3] = {v.x, v.y, v.z};
    std::array<std::uint32_t, 3> bits{};
    std::memcpy(bits.data(), values, sizeof values);
    return bits;
}

// A field of an array of structures, as Object's packet description hands the maps its local hits:
// the vec3 read is not the structure's first member, and the stride is not a vec3's.
struct Strided {
    float before;
    glm::vec3 value;
    int after;
};

// The packet maps give every vec3 the bits of the single map (pointToWorld, vectorToWorld,
// normalToWorld) and write no entry past `count`: the transforms above (rotations, non-uniform, tiny
// and huge scales, mirrors, shears, the identity) times random vec3s, counts that fill four lanes
// or leave one to three over, and among the normals zero ones (whose normalisation is NaN, the same
// NaN in both forms) and axis-aligned ones with signed zeros.
TEST(TransformTest, PacketMapsGiveEachVec3TheBitsOfTheSingleMap) {
    std::mt19937 random(20261226u);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    std::uniform_int_distribution<int> anyCount(0, 64);
    constexpr int capacity = 64;
    const glm::vec3 untouched(7.0f, -7.0f, 7.0f);
    int compared = 0;
    for (const Transform& transform : someTransforms(random)) {
        for (int round = 0; round < 8; ++round) {
            const int count = round == 0 ? capacity : round < 4 ? round : anyCount(random);
            Strided in[capacity];
            for (int k = 0; k < capacity; ++k) {
                in[k].before = 0.0f;
                in[k].after = k;
                if (k % 7 == 3) {
                    const float zero = k % 2 == 0 ? 0.0f : -0.0f;
                    in[k].value = k % 3 == 0 ? glm::vec3(zero) : glm::vec3(zero, zero, k % 2 == 0 ? 1.0f : -1.0f);
                } else {
                    in[k].value = glm::vec3(spread(random), normal(random), spread(random));
                }
            }
            glm::vec3 points[capacity];
            glm::vec3 vectors[capacity];
            glm::vec3 normals[capacity];
            for (int k = 0; k < capacity; ++k) {
                points[k] = vectors[k] = normals[k] = untouched;
            }
            transform.pointsToWorld(&in[0].value, sizeof(Strided), count, points);
            transform.vectorsToWorld(&in[0].value, sizeof(Strided), count, vectors);
            transform.normalsToWorld(&in[0].value, sizeof(Strided), count, normals);
            for (int k = 0; k < capacity; ++k) {
                const bool mapped = k < count;
                const glm::vec3& v = in[k].value;
                ASSERT_EQ(bitsOf(points[k]), bitsOf(mapped ? transform.pointToWorld(v) : untouched)) << "point " << k;
                ASSERT_EQ(bitsOf(vectors[k]), bitsOf(mapped ? transform.vectorToWorld(v) : untouched)) << "vector " << k;
                ASSERT_EQ(bitsOf(normals[k]), bitsOf(mapped ? transform.normalToWorld(v) : untouched)) << "normal " << k;
                compared += mapped ? 1 : 0;
            }
        }
    }
    EXPECT_GT(compared, 3000);
}

}  // namespace
}  // namespace tessera
