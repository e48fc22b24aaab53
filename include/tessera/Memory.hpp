#pragma once

#include <cstdint>
#include <string>

namespace tessera {

// The machine's physical memory in bytes (sysconf), or 0 where it cannot be told.
double physicalMemoryBytes();

// "1.5 GiB": a byte count for messages, in binary units.
std::string humanBytes(double bytes);

// Peak bytes per triangle while a mesh is made and its tree is built: the indexed mesh, the
// triangle copies the tree keeps, the tree and the build's scratch arrays. Measured on the
// level-8 icosphere (docs/performance.md, "Large meshes": peak resident memory over triangles),
// rounded up.
constexpr double peakBytesPerTriangle = 400.0;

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
