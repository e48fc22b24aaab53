#pragma once

#include "tessera/core/Memory.hpp"
#include "tessera/io/MeshCache.hpp"
#include "tessera/io/Parameters.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/io/TextureRequests.hpp"
#include "tessera/scene/SceneBuilder.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tessera {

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
    std::vector<ObjectRecord> objects;  // in file order, not made yet
    std::vector<TextureRequest> textureRequests;  // image maps, decoded once the objects are made
    Warnings textureWarnings;  // letter-case matches of texture names

    // The parameters of the JSON object `value` at JSON pointer `path` of this file.
    Parameters parameters(const nlohmann::json& value, std::string path) const {
        return Parameters(value, std::move(path), source);
    }
    // `path` as the file writes it, resolved against its folder.
    std::string resolve(const std::string& path) const;
    // The triangles of the meshes recorded so far.
    std::uint64_t recordedTriangles() const;
};

}  // namespace tessera
