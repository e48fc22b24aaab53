#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/io/TextureRequests.hpp"
#include "tessera/io/Warnings.hpp"
#include "tessera/scene/Scene.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tessera {

struct ObjLoadDetails;

struct ObjOptions {
    // Without normals in the file: angle-weighted vertex normals (true) or flat triangles (false).
    bool smooth = false;
    // A scene material for every triangle, in place of the MTL's; -1 keeps the MTL's.
    int materialOverride = -1;
    // The memory the scene's meshes may take, and the triangles the scene already holds: a file
    // whose faces would not fit fails before it is parsed, saying how much it would need.
    MemoryBudget memory;
    std::uint64_t trianglesBefore = 0;
    // Where the MTL's image maps go, to be loaded once the scene knows which materials are used
    // (loadRequestedTextures); nullptr: they are named in each Material's `maps` only.
    std::vector<TextureRequest>* textureRequests = nullptr;
    // How the MTL's normal maps (norm) store green: MTL files cannot say.
    NormalMapConvention normalConvention = NormalMapConvention::opengl;
    // Where loadObj says how it made the materials (for the mesh cache, io/MeshCache); may be null.
    ObjLoadDetails* details = nullptr;
};

// The MTL files an OBJ names on its mtllib lines, looked up by name: the file's text, or nullopt
// with `problem` saying why there is none (the OBJ then loads with its faces' default material).
using MtlSource = std::function<std::optional<std::string>(const std::string& name, std::string& problem)>;

// One MTL file that tinyobjloader asked for on an mtllib line: its name as written, and the text
// the MtlSource gave, or none where it gave a problem.
struct MtlLookup {
    std::string name;
    std::optional<std::string> text;
};

// What an OBJ's materials are made of besides the OBJ text: the MTL files its mtllib lines led to,
// in the order tinyobjloader asked for them, and the path of the first one named, whose folder the
// texture names are relative to. The same files give the same materials (addObjMaterials).
struct ObjMaterialFiles {
    std::vector<MtlLookup> lookups;
    std::string mtlPath;  // "" without an mtllib line
};

// How loadObj made a mesh's materials: from which files, the scene index of each MTL material in
// the MTL's order (none with a materialOverride), the warnings of the OBJ and MTL texts (those of
// the texture files they name come with each load, as the files are looked for), and the box
// around the file's positions.
struct ObjLoadDetails {
    ObjMaterialFiles materialFiles;
    std::vector<int> sceneMaterials;
    Warnings textWarnings;
    AABB positionBounds;  // objPositionBounds of the text
};

// The MtlSource of the regular files in `folder` (a name that leads to a folder, a device or
// nothing gives a problem).
MtlSource mtlFilesIn(const std::string& folder);

// Reads a Wavefront OBJ through tinyobjloader, triangulating polygons, into an indexed Mesh whose
// vertices are the distinct (position, normal, uv) triples of the file. The MTL's materials are
// added to `scene`, named "<obj file name>/<material name>", and mapped as docs/scene-format.md
// describes (Kd, Ka, Ks, Ns, Ni, d/Tr, illum, Ke, and the texture maps map_Kd, map_Ka, map_Ks,
// map_Ns, map_Pr, norm, bump/map_bump and map_d with their -s, -o, -clamp and -bm options, found
// relative to the MTL's folder, letter case ignored where only that matches, with a warning).
// Faces without a material get `defaultMaterial`.
// Warnings (a missing MTL, a skipped face) are appended to `warnings`. A file that cannot be read,
// holds an out-of-range index or a non-finite number, or has no triangles throws an input error
// naming the file.
Mesh loadObj(const std::string& path, const ObjOptions& options, int defaultMaterial, Scene& scene,
             Warnings& warnings);

// The materials an OBJ with these material files has, added to `scene` as loadObj adds them (named
// "<obj file name>/<material name>", image maps requested through `options`): the mesh cache's way to
// make the materials of a mesh it holds. Returns the scene index of each, in the MTL's order.
std::vector<int> addObjMaterials(const ObjMaterialFiles& files, const std::string& objPath, const ObjOptions& options,
                                 Scene& scene, Warnings& warnings);

// The box around the positions (v lines) of an OBJ file, in the file's coordinates, found without
// building the mesh (the automatic camera of a preview frames it; io/ModelPreview.hpp). Throws as
// loadObj does for a file that cannot be read or a number that is not finite. Empty without positions.
AABB objPositionBounds(const std::string& path);

// The same on OBJ text in memory, with MTL files from `mtlFiles`; messages and material names use
// `sourceName` as the file's name. loadObj is readInputFile, then this; the OBJ fuzzer
// (fuzz/ObjLoaderFuzzer.cpp) calls it directly.
Mesh loadObjText(const std::string& text, const std::string& sourceName, const MtlSource& mtlFiles,
                 const ObjOptions& options, int defaultMaterial, Scene& scene, Warnings& warnings);

}  // namespace tessera
