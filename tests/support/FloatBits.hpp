#pragma once

#include "tessera/core/Random.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <cstring>

// Numeric helpers the geometry tests share.
namespace tessera::testing {

// The IEEE bits of `value`, to compare results exactly (a NaN equals itself, 0 and -0 differ).
inline std::uint32_t bits(float value) {
    std::uint32_t b;
    std::memcpy(&b, &value, sizeof b);
    return b;
}

// A point uniform in the cube [-extent, extent]^3.
inline glm::vec3 randomPoint(Random& random, float extent) {
    return {extent * (2.0f * random.nextFloat() - 1.0f), extent * (2.0f * random.nextFloat() - 1.0f),
            extent * (2.0f * random.nextFloat() - 1.0f)};
}

}  // namespace tessera::testing
