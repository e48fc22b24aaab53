#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/geometry/Mesh.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

// What the geometry tests build trees over.
namespace tessera::testing {

// The box of each of the mesh's triangles, in the mesh's order (serially: TriangleSoup's build
// makes the same boxes on its threads).
inline std::vector<AABB> triangleBounds(const Mesh& mesh) {
    std::vector<AABB> bounds(mesh.triangles.size());
    for (std::size_t i = 0; i < bounds.size(); ++i) {
        for (std::uint32_t vertex : mesh.triangles[i]) {
            bounds[i].grow(mesh.positions[vertex]);
        }
    }
    return bounds;
}

}  // namespace tessera::testing
