#include "tessera/io/SceneFile.hpp"

#include <filesystem>

namespace tessera {

namespace fs = std::filesystem;

std::string SceneFile::resolve(const std::string& path) const {
    const fs::path p(path);
    if (p.is_absolute() || folder.empty()) {
        return p.string();
    }
    return (fs::path(folder) / p).lexically_normal().string();
}

void SceneFile::record(ObjectRecord object) {
    recordedTriangles_ += object.meshOf ? 0 : object.triangleCount();  // a shared mesh is held once
    objects.push_back(std::move(object));
}

}  // namespace tessera
