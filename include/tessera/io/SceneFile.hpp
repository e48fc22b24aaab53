#pragma once

#include "tessera/core/Memory.hpp"
#include "tessera/io/MeshCache.hpp"
#include "tessera/io/Parameters.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/io/TextureRequests.hpp"
#include "tessera/scene/SceneBuilder.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace tessera {

// What makes two `mesh` objects one mesh: the same OBJ file (its path as resolved against the
// scene's folder), read with the same options into the same space, culled alike. Objects with the
// same key share the first one's record (ObjectRecord::meshOf), so that a file 100,000 objects
// name is read, its materials added and its tree built and held once.
struct ObjFileKey {
    std::string path;
    bool smooth = false;
    NormalMapConvention normalConvention = NormalMapConvention::opengl;
    int materialOverride = -1;
    int defaultMaterial = 0;
    bool cullBackfaces = false;
    // The world point its positions were carried to the origin from: the render space's
    // (RenderSpace::worldOrigin), or 0 where they stay in the object's own space (a transform).
    std::array<double, 3> spaceOrigin{};

    bool operator<(const ObjFileKey& other) const {
        return std::tie(path, smooth, normalConvention, materialOverride, defaultMaterial, cullBackfaces, spaceOrigin) <
               std::tie(other.path, other.smooth, other.normalConvention, other.materialOverride,
                        other.defaultMaterial, other.cullBackfaces, other.spaceOrigin);
    }
};

// One scene file while it is read: where it is (for messages and relative paths), what it may take,
// and what its readers have recorded so far. The readers (ObjectReaders, MaterialReader,
// AnimationReader, SceneLoader) fill `description` with everything but the objects, which they
// record; buildScene makes those once the whole file is read.
struct SceneFile {
    std::string source;  // the file's name in messages
    std::string folder;  // relative paths are relative to it; "" for the current folder
    MemoryBudget memory;  // what the scene's meshes may take together
    MeshCache meshCache;  // where OBJ meshes may be found built; none unless the load options name it
    SceneDescription description;
    std::vector<ObjectRecord> objects;  // in file order, not made yet; add them with record()
    std::map<ObjFileKey, std::size_t> objFiles;  // the record that read each OBJ file, by its key
    std::vector<TextureRequest> textureRequests;  // image maps, decoded once the objects are made
    Warnings textureWarnings;  // letter-case matches of texture names

    // The parameters of the JSON object `value` at JSON pointer `path` of this file.
    Parameters parameters(const nlohmann::json& value, std::string path) const {
        return Parameters(value, std::move(path), source);
    }
    // `path` as the file writes it, resolved against its folder.
    std::string resolve(const std::string& path) const;
    // Adds the next object, in file order.
    void record(ObjectRecord object);
    // The triangles of the meshes recorded so far, a mesh that objects share counted once (they
    // hold one copy once built). Kept as they are recorded: every mesh object asks.
    std::uint64_t recordedTriangles() const { return recordedTriangles_; }

private:
    std::uint64_t recordedTriangles_ = 0;
};

}  // namespace tessera
