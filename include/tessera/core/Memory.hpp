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
// the budget is made, unless the caller sets another limit). The render's image and its buffers
// are set aside first (`imageBytes`, known from the scene file's "image" and the command line before
// any mesh is made), then the meshes take what they need, then the image textures decoded after them
// what is left. A scene that would need more fails before the part that does not fit is made, with
// a message that says how much each part would need and how much there is.
struct MemoryBudget {
    double machineBytes = availableMemoryBytes();  // what the machine had available
    double bytes = machineBytes;
    // Set aside for the render before the meshes are counted, and the words that name it in
    // messages ("the 800x600 image"); 0 and "" where the load renders nothing.
    double imageBytes = 0.0;
    std::string imageName;

    // The most triangles that fit, all meshes together, beside the image.
    std::uint64_t triangleLimit() const;
    // "N triangles need about X of memory and the 800x600 image Y, Z in all; this machine has W
    // available" (or "the limit is W"; without an image, only the triangles').
    std::string describeNeed(std::uint64_t triangles) const;
    // What is left for the textures once the image and meshes of `triangles` are counted (infinite
    // where the machine's memory cannot be told), and the words that say where it comes from:
    // " (this machine has W available, and the 800x600 image takes about Y of it and the scene's N
    // triangles about X)".
    double bytesLeftAfter(std::uint64_t triangles) const;
    std::string describeLeftAfter(std::uint64_t triangles) const;
    // "this machine has W available" or "the limit is W".
    std::string describeLimit() const;
};

}  // namespace tessera
