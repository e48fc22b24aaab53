#pragma once

#include "tessera/appearance/Material.hpp"
#include "tessera/io/Parameters.hpp"
#include "tessera/io/SceneFile.hpp"

#include <nlohmann/json.hpp>

namespace tessera {

// Reads the file's "materials" object (docs/scene-format.md, `materials`): each named material with
// its texture maps, added to the scene in file order. Image maps become texture requests, decoded
// once the scene knows which materials its objects use.
void readMaterials(const nlohmann::json& materials, SceneFile& file);

// An optional "normal_convention" key: "opengl" (the default) or "directx".
NormalMapConvention readNormalConvention(Parameters& parameters);

}  // namespace tessera
