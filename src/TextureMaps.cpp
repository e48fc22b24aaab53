#include "tessera/TextureMaps.hpp"

#include "tessera/Error.hpp"

namespace tessera {

std::shared_ptr<const Texture>& mapOf(Material& material, MapSlot slot) {
    switch (slot) {
        case MapSlot::diffuse: return material.texture;
        case MapSlot::ambientOcclusion: return material.ambientOcclusionMap;
        case MapSlot::specular: return material.specularMap;
        case MapSlot::shininess: return material.shininessMap;
        case MapSlot::roughness: return material.roughnessMap;
        case MapSlot::normal: return material.normalMap;
        case MapSlot::bump: return material.bumpMap;
        case MapSlot::opacity: break;
    }
    return material.opacityMap;
}

std::string& mapFileOf(TextureMapNames& names, MapSlot slot) {
    switch (slot) {
        case MapSlot::diffuse: return names.diffuse;
        case MapSlot::ambientOcclusion: return names.ambient;
        case MapSlot::specular: return names.specular;
        case MapSlot::shininess: return names.shininess;
        case MapSlot::roughness: return names.roughness;
        case MapSlot::normal: return names.normal;
        case MapSlot::bump: return names.bump;
        case MapSlot::opacity: break;
    }
    return names.opacity;
}

ColorSpace defaultColorSpace(MapSlot slot) {
    return slot == MapSlot::diffuse || slot == MapSlot::specular ? ColorSpace::srgb : ColorSpace::linear;
}

TextureLoadStats loadRequestedTextures(const std::vector<TextureRequest>& requests, Scene& scene,
                                       std::vector<std::string>& warnings) {
    const std::vector<bool> used = scene.materialsInUse();
    TextureCache cache;
    std::vector<bool> failed(scene.materials().size(), false);
    for (const TextureRequest& request : requests) {
        const auto index = static_cast<std::size_t>(request.material);
        if (!used[index]) {
            continue;  // only what some object shows is decoded
        }
        Material& material = scene.editMaterial(request.material);
        const std::string prefix = request.source + ": " + request.where + ": texture '" + request.written + "'";
        try {
            if (request.path.empty()) {
                throw Error(ExitCode::badInput, prefix + ": no such file");
            }
            std::shared_ptr<const TextureImage> image;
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
            warnings.push_back(std::string(error.what()) + "; the material shows magenta in its place");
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
