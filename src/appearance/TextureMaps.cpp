#include "tessera/appearance/TextureMaps.hpp"

namespace tessera {

const std::array<TextureMapKind, mapSlotCount>& textureMapKinds() {
    // Color maps (diffuse, specular) are sRGB-encoded; the others hold data and are read as linear.
    // roughness and shininess maps both set the Blinn-Phong exponent per hit: one effect switches both.
    static const std::array<TextureMapKind, mapSlotCount> kinds = {{
        {MapSlot::diffuse, "texture", "texture", "map_Kd", nullptr, ColorSpace::srgb, "texture", &Material::texture},
        {MapSlot::ambientOcclusion, "ambient occlusion map", "ao", "map_Ka", nullptr, ColorSpace::linear,
         "ambient_occlusion_map", &Material::ambientOcclusionMap},
        {MapSlot::specular, "specular map", "specular_map", "map_Ks", nullptr, ColorSpace::srgb, "specular_map",
         &Material::specularMap},
        {MapSlot::shininess, "shininess map", "shininess_map", "map_Ns", nullptr, ColorSpace::linear, "roughness_map",
         &Material::shininessMap},
        {MapSlot::roughness, "roughness map", "roughness", "map_Pr", nullptr, ColorSpace::linear, "roughness_map",
         &Material::roughnessMap},
        {MapSlot::normal, "normal map", "normal", "norm", nullptr, ColorSpace::linear, "normal_map",
         &Material::normalMap},
        {MapSlot::bump, "bump map", "bump", "bump", "map_bump", ColorSpace::linear, "bump_map", &Material::bumpMap},
        {MapSlot::opacity, "opacity map", "opacity", "map_d", nullptr, ColorSpace::linear, "opacity_map",
         &Material::opacityMap},
    }};
    return kinds;
}

const TextureMapKind& textureMapKind(MapSlot slot) {
    return textureMapKinds()[static_cast<std::size_t>(slot)];
}

}  // namespace tessera
