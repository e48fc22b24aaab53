#include "tessera/io/TextureRequests.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/io/TextureFile.hpp"

namespace tessera {

TextureLoadStats loadRequestedTextures(const std::vector<TextureRequest>& requests, Scene& scene,
                                       Warnings& warnings, const MemoryBudget& memory, std::uint64_t meshTriangles,
                                       MipLevels levels) {
    const std::vector<bool> used = scene.materialsInUse();
    TextureCache cache(memory.bytesLeftAfter(meshTriangles), memory.describeLeftAfter(meshTriangles), levels);
    std::vector<bool> failed(scene.materials().size(), false);
    for (const TextureRequest& request : requests) {
        const auto index = static_cast<std::size_t>(request.material);
        if (!used[index]) {
            continue;  // only what some object shows is decoded
        }
        Material& material = scene.editMaterial(request.material);
        const std::string prefix = readable(request.source) + ": " + request.where + ": texture " + quotedText(request.written);
        try {
            if (request.path.empty()) {
                throw Error(ExitCode::badInput, prefix + ": no such file");
            }
            std::shared_ptr<const MipMap> image;
            try {
                image = cache.load(request.path, request.space);
            } catch (const Error& error) {
                throw Error(ExitCode::badInput, prefix + ": " + error.what());
            }
            mapOf(material, request.slot) = std::make_shared<ImageTexture>(std::move(image), request.mapping);
        } catch (const Error& error) {
            if (request.required) {
                throw;
            }
            warnings.push_back({"textures cannot be used; their materials show magenta in their place",
                                quotedText(request.written),
                                std::string(error.what()) + "; the material shows magenta in its place"});
            mapOf(material, request.slot).reset();
            failed[index] = true;
        }
    }
    const glm::vec3 magenta(missingTextureMagenta[0], missingTextureMagenta[1], missingTextureMagenta[2]);
    for (std::size_t i = 0; i < failed.size(); ++i) {
        if (failed[i]) {
            scene.editMaterial(static_cast<int>(i)).texture = std::make_shared<ConstantTexture>(magenta);
        }
    }
    return {cache.loadedCount(), cache.memoryBytes()};
}

}  // namespace tessera
