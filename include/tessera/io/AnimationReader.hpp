#pragma once

#include "tessera/io/Parameters.hpp"
#include "tessera/io/SceneFile.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <vector>

namespace tessera {

// Reads the file's "animation" block (docs/scene-format.md, `animation`) into
// file.description.animation and checks every whole frame. `objects` is the file's "objects" array
// (for the still transforms of animated objects), or nullptr.
// Contract: the camera, the lights and the objects are read already (tracks name them by index).
void readAnimation(Parameters& animation, const nlohmann::json* objects, SceneFile& file);

// Which of the file's `count` objects its animation block moves, read leniently from `root`: entries
// that are not well formed are left to readAnimation, which reports them.
std::vector<bool> animatedObjects(const nlohmann::json& root, std::size_t count);

}  // namespace tessera
