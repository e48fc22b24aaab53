#pragma once

#include <cstdint>
#include <string>

namespace tessera {

// The machine's physical memory in bytes (sysconf), or 0 where it cannot be told.
double physicalMemoryBytes();

// The memory a new allocation can have without swapping, in bytes: Linux's MemAvailable
// (/proc/meminfo: free memory plus the page cache and reclaimable slabs it can drop), else the free
// pages (sysconf), else the physical memory; 0 where none can be told. It changes from moment to
// moment: a check takes it once and holds to that figure.
double availableMemoryBytes();

// "1.5 GiB": a byte count for messages, in binary units.
std::string humanBytes(double bytes);

// Peak bytes per triangle while a mesh is made, its tree built and the scene rendered: the indexed
// mesh, the triangle copies the tree keeps, the tree and the build's scratch arrays. The level-8
// icosphere peaks at 166 bytes per triangle, program and 1000 x 1000 image included
// (docs/performance.md, "Large meshes"); 200 leaves room for the mesh's own shape. A lower
// bound for OBJ meshes, which hold tinyobjloader's arrays besides while they are converted.
constexpr double peakBytesPerTriangle = 200.0;

// The memory one scene load may take: `bytes` in all (the memory the machine has available when
// the budget is made, unless the caller sets another limit), shared by its meshes and then by the
// image textures decoded after them. A scene that would need more fails before the part that does
// not fit is made, with a message that says how much it would need.
struct MemoryBudget {
    double machineBytes = availableMemoryBytes();  // what the machine had available
    double bytes = machineBytes;

    // The most triangles that fit, all meshes together.
    std::uint64_t triangleLimit() const;
    // "N triangles need about X of memory; this machine has Y available" (or "the limit is Y").
    std::string describeNeed(std::uint64_t triangles) const;
    // What is left for the textures once meshes of `triangles` are counted (infinite where the
    // machine's memory cannot be told), and the words that say where it comes from: " (this
    // machine has Y available, and the scene's N triangles take about X of it)".
    double bytesLeftAfter(std::uint64_t triangles) const;
    std::string describeLeftAfter(std::uint64_t triangles) const;
};

}  // namespace tessera
