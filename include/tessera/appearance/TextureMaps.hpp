#pragma once

#include "tessera/appearance/Material.hpp"
#include "tessera/appearance/Texture.hpp"

#include <array>
#include <memory>

namespace tessera {

// Everything tessera says about one kind of texture map, in one place: the scene reader, the MTL
// reader, the effect analysis and the renderer's switches all loop over textureMapKinds() rather than
// spell the kinds out again. docs/scene-format.md has the same table for readers.
struct TextureMapKind {
    MapSlot slot;
    const char* what;         // in messages: "normal map"
    const char* sceneKey;     // the key of a scene file's material: "normal"
    const char* mtlKeyword;   // the MTL statement: "norm"
    const char* mtlAlias;     // another MTL statement tinyobjloader reads for it ("map_bump"), or nullptr
    ColorSpace colorSpace;    // how its image files are encoded unless they say otherwise
    const char* effect;       // the name of the Effect that turns its lookups on or off ("normal_map")
    std::shared_ptr<const Texture> Material::*map;  // where a material keeps it
};

// Every kind, in MapSlot order: textureMapKinds()[i].slot == MapSlot(i).
const std::array<TextureMapKind, mapSlotCount>& textureMapKinds();
const TextureMapKind& textureMapKind(MapSlot slot);

// The member of `material` that holds the map for `slot`.
inline std::shared_ptr<const Texture>& mapOf(Material& material, MapSlot slot) {
    return material.*textureMapKind(slot).map;
}
inline const std::shared_ptr<const Texture>& mapOf(const Material& material, MapSlot slot) {
    return material.*textureMapKind(slot).map;
}

}  // namespace tessera
