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

std::uint64_t SceneFile::recordedTriangles() const {
    std::uint64_t count = 0;
    for (const ObjectRecord& record : objects) {
        count += record.triangleCount();
    }
    return count;
}

}  // namespace tessera
