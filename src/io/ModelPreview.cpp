#include "tessera/io/ModelPreview.hpp"

#include "tessera/io/MeshCache.hpp"
#include "tessera/io/ObjLoader.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace tessera {

namespace fs = std::filesystem;

namespace {

// A JSON array of a point, with every digit a float has.
std::string jsonPoint(const glm::vec3& p) {
    char text[128];
    std::snprintf(text, sizeof text, "[%.9g, %.9g, %.9g]", p.x, p.y, p.z);
    return text;
}

std::string jsonNumber(float value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", value);
    return text;
}

// A JSON string: the name of a file, its quotes and backslashes escaped.
std::string jsonString(const std::string& text) {
    std::string quoted = "\"";
    for (const char c : text) {
        if (c == '"' || c == '\\') {
            quoted += '\\';
        }
        quoted += c;
    }
    return quoted + "\"";
}

// The box the automatic camera frames: from the mesh cache where it holds the OBJ as it is now
// (the preview's mesh: not smoothed, its own materials, and the tree settings of the command line
// or the defaults, as the preview's scene text sets none), else from the file.
AABB positionBoundsOf(const std::string& objPath, const LoadOptions& options) {
    const MeshCache cache(options.meshCacheFolder);
    if (cache.enabled()) {
        TreeSettings tree;
        tree.maxLeafSize = options.maxLeafSize.value_or(tree.maxLeafSize);
        tree.builder = options.builder.value_or(tree.builder);
        if (const std::optional<MeshCacheKey> key = MeshCache::keyOf(objPath, ObjOptions{}, tree, glm::dvec3(0.0))) {
            if (const std::optional<AABB> bounds = cache.positionBounds(*key)) {
                return *bounds;
            }
        }
    }
    return objPositionBounds(objPath);
}

}  // namespace

bool isModelFile(const std::string& path) {
    std::string extension = fs::path(path).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension == ".obj";
}

CameraSettings framingCamera(const AABB& bounds, float fovDegrees) {
    // A box of no size (every position the same point) is framed as a sphere of one scene unit.
    const float diagonal = glm::length(bounds.extent());
    const float radius = diagonal > 0.0f ? 0.5f * diagonal : 1.0f;
    const float azimuth = glm::radians(45.0f);
    const float elevation = glm::radians(30.0f);
    const glm::vec3 towardEye(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                              std::cos(azimuth) * std::cos(elevation));
    // The sphere fits the view when its center is radius / sin(fov / 2) away.
    const float distance = radius / std::sin(0.5f * glm::radians(fovDegrees));
    CameraSettings camera;
    camera.lookAt = bounds.center();
    camera.eye = camera.lookAt + distance * towardEye;
    camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    camera.fovDegrees = fovDegrees;
    return camera;
}

SceneDescription loadModelPreview(const std::string& objPath, const LoadOptions& options) {
    const AABB bounds = positionBoundsOf(objPath, options);
    AABB framed = bounds;
    if (framed.empty()) {
        framed.grow(glm::vec3(0.0f));  // no positions: loading the mesh below says what is wrong
    }
    const CameraSettings camera = framingCamera(framed, 40.0f);
    // The lights stand where a photographer's would, relative to the camera: the key above and to
    // the left, the fill lower on the right; intensities scaled by the squared distance so that
    // the irradiance at the model's center (0.9 and 0.35) does not depend on its size.
    const glm::vec3 forward = glm::normalize(camera.lookAt - camera.eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::vec3 up = glm::cross(right, forward);
    const float distance = glm::length(camera.lookAt - camera.eye);
    const glm::vec3 key = camera.eye + distance * (0.8f * up - 0.6f * right);
    const glm::vec3 fill = camera.eye + distance * (0.2f * up + 0.9f * right);
    const auto intensity = [&](const glm::vec3& light, float irradiance) {
        const float d = glm::length(light - camera.lookAt);
        return irradiance * d * d;
    };
    const fs::path path(objPath);
    const std::string text = std::string("{\"camera\": {\"eye\": ") + jsonPoint(camera.eye) +
                             ", \"look_at\": " + jsonPoint(camera.lookAt) + ", \"up\": [0, 1, 0], \"fov\": 40},\n"
                             "\"image\": {\"width\": 800, \"height\": 600, \"spp\": 4},\n"
                             "\"render\": {\"ambient\": 0.08, \"background\": [0.18, 0.19, 0.21]},\n"
                             "\"lights\": [{\"position\": " + jsonPoint(key) + ", \"intensity\": " +
                             jsonNumber(intensity(key, 0.9f)) + "},\n {\"position\": " + jsonPoint(fill) +
                             ", \"intensity\": " + jsonNumber(intensity(fill, 0.35f)) + "}],\n"
                             "\"objects\": [{\"type\": \"mesh\", \"file\": " +
                             jsonString(path.filename().string()) + "}]}";
    return loadSceneText(text, objPath, path.parent_path().string(), options);
}

}  // namespace tessera
