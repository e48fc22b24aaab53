#pragma once

#include <cstdint>

namespace tessera {

// Rays traced, by kind. Each render thread counts into its own copy; copies are summed per tile.
struct RayCounters {
    std::uint64_t primary = 0;
    std::uint64_t shadow = 0;          // toward point lights
    std::uint64_t areaShadow = 0;      // toward points drawn on area lights (emitters)
    std::uint64_t reflection = 0;
    std::uint64_t refraction = 0;
    std::uint64_t cutout = 0;          // rays continued past a cut-out (opacity map) texel
    std::uint64_t textureLookups = 0;  // texture evaluations in shading and cut-out tests (not rays)

    std::uint64_t total() const { return primary + shadow + areaShadow + reflection + refraction + cutout; }
    RayCounters& operator+=(const RayCounters& other);
};

}  // namespace tessera
