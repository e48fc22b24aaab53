// libFuzzer target: OBJ and MTL text, in memory, through tessera's OBJ conversion (loadObjText:
// its own prescan, index checks, polygon split, vertex deduplication and normals) and the tree
// build of the resulting mesh, then a few rays. The input is the OBJ text, optionally followed by a
// line "@mtl" and the text every mtllib name resolves to. Exceptions other than tessera::Error
// escape and count as crashes (see SceneLoaderFuzzer.cpp). Run by `make fuzz`.
#include "tessera/core/Error.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/ObjLoader.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    const std::string separator = "\n@mtl\n";
    const std::size_t split = input.find(separator);
    const std::string obj = input.substr(0, split);
    const std::string mtl = split == std::string::npos ? "" : input.substr(split + separator.size());
    const tessera::MtlSource mtlFiles = [&](const std::string&, std::string& problem) -> std::optional<std::string> {
        if (split == std::string::npos) {
            problem = "is not in the input";
            return std::nullopt;
        }
        return mtl;
    };

    tessera::ObjOptions options;
    options.smooth = size % 2 == 1;  // both normal paths, chosen by the input
    options.memory.bytes = 4.0 * 1024.0 * 1024.0;  // about 20,000 triangles, as in SceneLoaderFuzzer.cpp
    tessera::Scene scene;
    tessera::Warnings warnings;
    try {
        const int defaultMaterial = scene.addMaterial(tessera::Material{});
        tessera::Mesh mesh = tessera::loadObjText(obj, "fuzz.obj", mtlFiles, options, defaultMaterial, scene, warnings);
        const tessera::TriangleSoup soup(std::move(mesh), tessera::TreeSettings{});
        // Rays along each axis through the origin, from both sides.
        for (int axis = 0; axis < 3; ++axis) {
            for (const float side : {-1.0f, 1.0f}) {
                tessera::Ray ray;
                ray.origin = glm::vec3(0.0f);
                ray.origin[axis] = 1e3f * side;
                ray.direction = glm::vec3(0.0f);
                ray.direction[axis] = -side;
                tessera::SurfaceHit hit;
                soup.intersect(ray, 1e30f, hit);
                soup.occluded(ray, 1e30f);
            }
        }
    } catch (const tessera::Error&) {
        // bad input, reported as such
    }
    return 0;
}
