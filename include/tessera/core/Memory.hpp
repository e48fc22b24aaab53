#pragma once

#include <cstdint>
#include <string>

namespace tessera {

// The machine's physical memory in bytes (sysconf), or 0 where it cannot be told.
double physicalMemoryBytes();

// "1.5 GiB": a byte count for messages, in binary units.
std::string humanBytes(double bytes);

// Peak bytes per triangle while a mesh is made, its tree built and the scene rendered: the indexed
// mesh, the triangle copies the tree keeps, the tree and the build's scratch arrays. The level-8
// icosphere peaks at 166 bytes per triangle, program and 1000 x 1000 image included
// (docs/performance.md, "Large meshes"); 200 leaves room for the mesh's own shape. A lower
// bound for OBJ meshes, which hold tinyobjloader's arrays besides while they are converted.
constexpr double peakBytesPerTriangle = 200.0;

// The memory a scene's meshes may take while loading: `bytes` in all (the machine's physical
// memory unless the caller says otherwise). A scene that would need more fails before any of it
// is made, with a message that says how much it would need.
struct MemoryBudget {
    double bytes = physicalMemoryBytes();

    // The most triangles that fit, all meshes together.
    std::uint64_t triangleLimit() const;
    // " needs about X of memory; this machine has Y" (or "... tessera may use Y") for `triangles`.
    std::string describeNeed(std::uint64_t triangles) const;
};

}  // namespace tessera
