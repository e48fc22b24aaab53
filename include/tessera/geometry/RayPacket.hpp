#pragma once

#include "tessera/core/Ray.hpp"

#include <cstdint>

namespace tessera {

// Up to 64 rays traced through the wide trees together (Wald, Slusallek, Benthin, Wagner 2001,
// "Interactive Rendering with Coherent Ray Tracing"): a tile's primary rays for one sample index
// (4 x 4 or 8 x 8 pixels), or the shadow rays of those samples toward one point light. Lane i is
// ray[i] with the limit tMax[i] (hits need 0 < t < tMax[i]); only the lanes whose bit is set in
// `active` are traced. Every lane gets exactly the hit the single-ray walk gives that ray (same
// primitive, same t bits); packets only save work where their rays are coherent.
struct RayPacket {
    static constexpr int capacity = 64;
    using Mask = std::uint64_t;  // bit i: lane i

    Ray ray[capacity];
    float tMax[capacity];
    int size = 0;  // lanes [0, size) are filled
    Mask active = 0;

    // Appends an active lane; contract: size < capacity.
    void add(const Ray& r, float limit) {
        ray[size] = r;
        tMax[size] = limit;
        active |= Mask{1} << size;
        ++size;
    }

    // The active lanes i for which accepts(i) is true, asked one lane at a time in lane order: how a
    // packet query answers through a single-ray test.
    template <class Accepts>
    Mask activeLanesWhere(Accepts&& accepts) const {
        Mask accepted = 0;
        for (Mask m = active; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            if (accepts(i)) {
                accepted |= Mask{1} << i;
            }
        }
        return accepted;
    }
};

}  // namespace tessera
