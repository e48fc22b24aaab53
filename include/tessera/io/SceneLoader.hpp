#pragma once

#include "tessera/core/Error.hpp"
#include "tessera/core/RenderSpace.hpp"
#include "tessera/io/Warnings.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/io/TextureRequests.hpp"
#include "tessera/scene/Animation.hpp"
#include "tessera/scene/Camera.hpp"
#include "tessera/scene/EffectRequests.hpp"
#include "tessera/scene/RenderSettings.hpp"
#include "tessera/scene/Scene.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tessera {

// Everything a scene file says: the world, the camera, the render settings and the output path.
// Positions in `scene` and `camera` are in render space (RenderSpace.hpp): the world translated so
// that the camera's eye is the origin; `renderSpace` maps them back to the file's world space.
struct SceneDescription {
    Scene scene;  // built: every tree is ready
    CameraSettings camera;       // in render space: the eye is at the origin
    CameraSettings worldCamera;  // as the file states it, in world space (for messages and checks)
    RenderSpace renderSpace;
    RenderSettings render;
    TreeSettings tree;
    EffectRequests effects;  // from the file's "effects": off where it says false, automatic elsewhere
    TriangleTest triangleTest = TriangleTest::watertight;  // render.intersector
    std::string outputPath;  // resolved against the scene file's folder; empty if the file names none
    double buildSeconds = 0.0;          // spent building trees (included in no other time)
    Warnings warnings;  // for the user: a missing MTL, a skipped face, ... (io/Warnings.hpp)
    // What --verbose adds to the warnings: how each OBJ mesh was loaded (from the mesh cache, or
    // why not, and whether it was cached; io/MeshCache).
    std::vector<std::string> notes;
    Animation animation;  // the file's "animation"; not animated (frameCount 0) without one
    TextureLoadStats textures;          // the image textures decoded (those of materials in use)
    // The files the scene was read from, which no output may replace: the scene file, its meshes'
    // OBJ files, its image textures and the MTL files that name them.
    std::vector<std::string> inputFiles;
};

// --eye, --look-at and --fov: where the command line places the camera, in world space, in place of
// what the scene file says (or of a preview's automatic camera). Given before loading, because the
// render space is centered on the eye as the file is read.
struct CameraOverride {
    std::optional<glm::dvec3> eye;
    std::optional<glm::dvec3> lookAt;
    std::optional<float> fovDegrees;
    bool any() const { return eye || lookAt || fovDegrees; }
};

// Settings the command line gives before loading, because loading uses them: the trees are built
// once the file is read, before loading returns.
struct LoadOptions {
    CameraOverride camera;
    std::optional<int> maxLeafSize;
    std::optional<AABBoxTree::Builder> builder;
    std::optional<TriangleTest> triangleTest;
    // The memory the render's image, the scene's meshes and its image textures may take together
    // (bytes); what the machine has available when the load begins, when unset. The image is set
    // aside first; a scene whose meshes would need more than the rest fails before they are made, a
    // texture that would pass what they leave before it is decoded (docs/reliability.md, "Limits").
    std::optional<double> memoryLimitBytes;
    // Whether the budget sets the render's image aside (render/RenderMemory): off for a load that
    // renders nothing with the scene's settings (`tessera info`, the fuzzers).
    bool reservesImage = true;
    // The command line's overrides of the scene file's render settings (RenderFlags), laid over a
    // copy of the file's once its "image" and "render" are read, so that the image set aside is the
    // one that will be rendered; may be empty. The loaded scene keeps the file's settings: the
    // flags are applied to them, and checked, after loading (RenderFlags::applyTo).
    std::function<void(RenderSettings&)> renderOverrides;
    // The folder of the mesh cache (io/MeshCache): OBJ meshes are read from it when it holds them
    // and written to it once built. Empty: no cache.
    std::string meshCacheFolder;
};

// Reads a JSON scene (docs/scene-format.md), or, for a model file (an OBJ: io/ModelPreview.hpp),
// the preview scene that frames it. Throws Error (exit code 3) with a message naming the
// file, the line and column (syntax errors) or the JSON path (for example /objects/2/radius), and
// what is wrong; unknown keys get a "did you mean" suggestion.
SceneDescription loadSceneFile(const std::string& path, const LoadOptions& options = {});

// The same from text; `sourceName` names it in messages and `baseFolder` resolves relative paths.
SceneDescription loadSceneText(const std::string& text, const std::string& sourceName,
                               const std::string& baseFolder, const LoadOptions& options = {});

}  // namespace tessera
