#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/scene/Camera.hpp"

#include <string>

namespace tessera {

// Whether `path` names a model file that tessera previews on its own (`tessera render model.obj`):
// an OBJ, by its extension in any letter case.
bool isModelFile(const std::string& path);

// The camera of a preview, in world space: a three-quarter view (from the front right, 30° above,
// looking at the box's center) far enough back that the sphere around `bounds` fits a vertical
// field of view of `fovDegrees`, and so any image at least as wide as tall. Contract: bounds not empty.
CameraSettings framingCamera(const AABB& bounds, float fovDegrees);

// A scene for a bare model file (docs/command-line.md, "Previews"): the mesh with its own
// materials (MTL), framingCamera over its positions, a key and a fill light placed from the camera
// and scaled to the model's size, a little ambient light, 800 x 600 at 4 spp. `options` apply as to
// a scene file (its camera override replaces the automatic camera). Throws as loadObj does.
SceneDescription loadModelPreview(const std::string& objPath, const LoadOptions& options = {});

}  // namespace tessera
