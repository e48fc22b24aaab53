#pragma once

#include "tessera/appearance/MipMap.hpp"
#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/io/Warnings.hpp"
#include "tessera/scene/Scene.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera {

// An image map that a scene or MTL file names, to be decoded once the scene knows which materials
// its objects use.
struct TextureRequest {
    int material = 0;
    MapSlot slot = MapSlot::diffuse;
    std::string path;       // the file found (after letter-case matching); "" when none was found
    std::string written;    // the name as the file wrote it
    ColorSpace space = ColorSpace::srgb;
    TextureMapping mapping;
    std::string source;     // the scene or MTL file that names it
    std::string where;      // its place there: a JSON pointer, or "material 'brick', map_Kd"
    bool required = false;  // scene file: a failure is an error; MTL: a warning and a magenta albedo
};

// What loading the textures cost, for the stats.
struct TextureLoadStats {
    std::size_t loaded = 0;       // distinct decoded images
    std::size_t memoryBytes = 0;  // their texels and their mip-maps'
};

// Decodes the requested images of the materials that some object uses (each file once, through one
// cache, within what `memory` has left after the scene's `meshTriangles`) and sets the maps. A required request that fails throws an input error naming its source,
// place and file; any other that fails adds a warning naming the same, and its material's albedo
// becomes magenta so that the failure shows in the image. `levels`: whether the images' mip-map
// pyramids are built (MipLevels::imageOnly where the render's lookups are bilinear).
TextureLoadStats loadRequestedTextures(const std::vector<TextureRequest>& requests, Scene& scene,
                                       Warnings& warnings, const MemoryBudget& memory, std::uint64_t meshTriangles,
                                       MipLevels levels);

// The albedo that marks a material whose texture could not be loaded.
constexpr float missingTextureMagenta[3] = {1.0f, 0.0f, 1.0f};

}  // namespace tessera
