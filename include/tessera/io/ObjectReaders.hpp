#pragma once

#include "tessera/core/RenderSpace.hpp"
#include "tessera/io/Parameters.hpp"
#include "tessera/io/SceneFile.hpp"
#include "tessera/scene/Animation.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace tessera {

// Reads the file's "objects" array (docs/scene-format.md, `objects`) into file.objects, in order,
// each by the reader its "type" names in one table (sphere, plane, cone, mesh, icosphere, cube,
// grid, lathe). Meshes are generated or read from their OBJ files here; their trees are built
// later, by buildScene. `animated[i]` says whether the animation block moves object i.
// Contract: the materials are read already (objects name them).
void readObjects(const nlohmann::json& objects, const std::vector<bool>& animated, SceneFile& file);

// A "transform" object (translate, rotate, scale); `space` carries the translation into render space.
TransformParts readTransformParts(Parameters& transform, const RenderSpace& space);

}  // namespace tessera
