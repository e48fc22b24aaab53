#pragma once

#include "tessera/appearance/Material.hpp"
#include "tessera/appearance/Texture.hpp"

#include <memory>
#include <string>

namespace tessera {

// The texture maps a material can have (Material's map members).
enum class MapSlot { diffuse, ambientOcclusion, specular, shininess, roughness, normal, bump, opacity };

// The member of `material` that holds the map for `slot`.
std::shared_ptr<const Texture>& mapOf(Material& material, MapSlot slot);
// Where the file name is kept for messages (Material::maps).
std::string& mapFileOf(TextureMapNames& names, MapSlot slot);
// Color maps (diffuse, specular) are sRGB-encoded; the others hold data and are read as linear.
ColorSpace defaultColorSpace(MapSlot slot);

}  // namespace tessera
