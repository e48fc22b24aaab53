#include "tessera/appearance/TextureMaps.hpp"

#include "tessera/core/Error.hpp"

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

}  // namespace tessera
