#include "tessera/io/SceneLoader.hpp"

#include "tessera/core/Image.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/TextureFile.hpp"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

namespace tessera {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string describe(const json& value) {
    switch (value.type()) {
        case json::value_t::null: return "null";
        case json::value_t::boolean: return "a boolean";
        case json::value_t::string: return "a string";
        case json::value_t::array: return "an array";
        case json::value_t::object: return "an object";
        default: return "a number";
    }
}

// Reads one scene file's JSON, remembering the file name for messages. Every accessor takes the JSON
// pointer of the value it reads, so a message can say exactly where the problem is.
class SceneReader {
public:
    SceneReader(std::string sourceName, std::string baseFolder, const LoadOptions& options)
        : source_(std::move(sourceName)), baseFolder_(std::move(baseFolder)), options_(options) {}

    SceneDescription read(const std::string& text);

private:
    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw inputError(source_, where, what);
    }

    MemoryBudget memoryBudget() const {
        MemoryBudget budget;
        if (options_.memoryLimitBytes) {
            budget.bytes = *options_.memoryLimitBytes;
        }
        return budget;
    }

    // Fails before any mesh is made when the generated meshes (icosphere, grid) together would not
    // fit the memory budget, at the first object that goes over. Values the full read rejects are
    // left to it; OBJ files are counted when they are read (loadObj).
    void checkGeneratedMeshesFit(const json& objects) const {
        const MemoryBudget budget = memoryBudget();
        std::uint64_t total = 0;
        for (std::size_t i = 0; i < objects.size(); ++i) {
            const json& object = objects[i];
            if (!object.is_object() || !object.contains("type") || !object.at("type").is_string()) {
                continue;
            }
            const std::string type = object.at("type").get<std::string>();
            const auto cells = [](const json& v) {
                return v.is_number() && v.get<double>() >= 1.0 && v.get<double>() <= 4096.0
                           ? static_cast<std::uint64_t>(v.get<double>())
                           : 0ull;
            };
            if (type == "icosphere" && object.contains("subdivisions") && object.at("subdivisions").is_number_integer()) {
                const auto subdivisions = object.at("subdivisions").get<std::int64_t>();
                total += subdivisions >= 0 && subdivisions <= 10 ? 20ull << (2 * subdivisions) : 0;  // 20 * 4^n
            } else if (type == "grid" && object.contains("cells")) {
                const json& count = object.at("cells");
                if (count.is_number()) {
                    total += 2 * cells(count) * cells(count);
                } else if (count.is_array() && count.size() == 2) {
                    total += 2 * cells(count[0]) * cells(count[1]);
                }
            }
            if (total > budget.triangleLimit()) {
                fail("/objects/" + std::to_string(i),
                     "too large for memory: " + budget.describeNeed(total) + " (the generated meshes up to here)");
            }
        }
    }

    // Fails, before the mesh is made, when `triangles` more would not fit the memory budget.
    void checkFits(std::uint64_t triangles, const std::string& where, const SceneDescription& scene) const {
        const MemoryBudget budget = memoryBudget();
        const std::uint64_t total = scene.scene.triangleCount() + triangles;
        if (total > budget.triangleLimit()) {
            fail(where, "too large for memory: " + budget.describeNeed(total) + " (the scene's meshes up to here)");
        }
    }

    // Checks that `value` is an object whose keys are all in `allowed`.
    void expectObject(const json& value, const std::string& where, const std::vector<std::string>& allowed) const {
        if (!value.is_object()) {
            fail(where.empty() ? "/" : where, "expected an object, got " + describe(value));
        }
        for (const auto& item : value.items()) {
            if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
                fail(where + "/" + item.key(), "unknown key '" + item.key() + "'" + suggestion(item.key(), allowed));
            }
        }
    }

    float finiteFloat(const json& value, const std::string& where) const {
        if (!value.is_number()) {
            fail(where, "expected a number, got " + describe(value));
        }
        const double number = value.get<double>();
        if (!std::isfinite(number) || std::fabs(number) > static_cast<double>(std::numeric_limits<float>::max())) {
            fail(where, "number " + value.dump() + " is not finite in single precision");
        }
        return static_cast<float>(number);
    }

    // A number that is finite and within float range, kept in double (for positions, which are
    // translated into render space before they are rounded to float).
    double finiteDouble(const json& value, const std::string& where) const {
        finiteFloat(value, where);
        return value.get<double>();
    }

    float number(const json& parent, const std::string& where, const char* key, float fallback) const {
        return parent.contains(key) ? finiteFloat(parent.at(key), where + "/" + key) : fallback;
    }

    // A number that must lie in (low, high) or [low, high], per `openLow` and `openHigh`.
    float numberIn(const json& parent, const std::string& where, const char* key, float fallback, float low,
                   float high, bool openLow, bool openHigh) const {
        const float value = number(parent, where, key, fallback);
        const bool aboveLow = openLow ? value > low : value >= low;
        const bool belowHigh = openHigh ? value < high : value <= high;
        if (!aboveLow || !belowHigh) {
            std::ostringstream range;
            range << (openLow ? "(" : "[") << low << ", ";
            if (std::isinf(high)) {
                range << "inf)";
            } else {
                range << high << (openHigh ? ")" : "]");
            }
            std::ostringstream got;
            got << value;
            fail(where + "/" + key, "must be in " + range.str() + ", got " + got.str());
        }
        return value;
    }

    long long integer(const json& parent, const std::string& where, const char* key, long long fallback,
                      long long low, long long high) const {
        if (!parent.contains(key)) {
            return fallback;
        }
        const json& value = parent.at(key);
        const std::string at = where + "/" + key;
        if (!value.is_number_integer()) {
            if (value.is_number_float() && std::isfinite(value.get<double>()) &&
                value.get<double>() == std::floor(value.get<double>()) && std::fabs(value.get<double>()) < 9e15) {
                return checkRange(static_cast<long long>(value.get<double>()), at, low, high);
            }
            fail(at, "expected an integer, got " + (value.is_number() ? value.dump() : describe(value)));
        }
        if (value.is_number_unsigned() && value.get<unsigned long long>() > static_cast<unsigned long long>(high)) {
            fail(at, "must be in [" + std::to_string(low) + ", " + std::to_string(high) + "], got " + value.dump());
        }
        return checkRange(value.get<long long>(), at, low, high);
    }

    long long checkRange(long long value, const std::string& at, long long low, long long high) const {
        if (value < low || value > high) {
            fail(at, "must be in [" + std::to_string(low) + ", " + std::to_string(high) + "], got " +
                         std::to_string(value));
        }
        return value;
    }

    bool boolean(const json& parent, const std::string& where, const char* key, bool fallback) const {
        if (!parent.contains(key)) {
            return fallback;
        }
        if (!parent.at(key).is_boolean()) {
            fail(where + "/" + key, "expected true or false, got " + describe(parent.at(key)));
        }
        return parent.at(key).get<bool>();
    }

    std::string string(const json& parent, const std::string& where, const char* key) const {
        if (!parent.contains(key)) {
            fail(where, std::string("missing key '") + key + "'");
        }
        if (!parent.at(key).is_string()) {
            fail(where + "/" + key, "expected a string, got " + describe(parent.at(key)));
        }
        return parent.at(key).get<std::string>();
    }

    glm::vec3 vec3Value(const json& value, const std::string& where) const {
        if (!value.is_array() || value.size() != 3) {
            fail(where, "expected an array of 3 numbers, got " +
                            (value.is_array() ? "an array of " + std::to_string(value.size()) : describe(value)));
        }
        return {finiteFloat(value[0], where + "/0"), finiteFloat(value[1], where + "/1"),
                finiteFloat(value[2], where + "/2")};
    }

    glm::dvec3 dvec3Value(const json& value, const std::string& where) const {
        if (!value.is_array() || value.size() != 3) {
            fail(where, "expected an array of 3 numbers, got " +
                            (value.is_array() ? "an array of " + std::to_string(value.size()) : describe(value)));
        }
        return {finiteDouble(value[0], where + "/0"), finiteDouble(value[1], where + "/1"),
                finiteDouble(value[2], where + "/2")};
    }

    // A position [x, y, z] in the file's world space (or, under a "transform", in the object's own
    // space: pass a RenderSpace{} then), returned in render space.
    glm::vec3 point(const json& parent, const std::string& where, const char* key, const glm::dvec3& fallback,
                    const RenderSpace& space) const {
        const std::string at = where + "/" + key;
        const glm::vec3 p = space.fromWorld(parent.contains(key) ? dvec3Value(parent.at(key), at) : fallback);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            fail(at, "is too far from the camera's eye to be represented in single precision");
        }
        return p;
    }

    glm::vec3 vec3(const json& parent, const std::string& where, const char* key, const glm::vec3& fallback) const {
        return parent.contains(key) ? vec3Value(parent.at(key), where + "/" + key) : fallback;
    }

    // One number for both components, or [a, b].
    glm::vec2 numberOrPair(const json& parent, const std::string& where, const char* key, float fallback) const {
        if (!parent.contains(key)) {
            return glm::vec2(fallback);
        }
        const json& v = parent.at(key);
        const std::string at = where + "/" + key;
        if (v.is_number()) {
            return glm::vec2(finiteFloat(v, at));
        }
        if (!v.is_array() || v.size() != 2) {
            fail(at, "expected a number or an array of 2 numbers, got " + describe(v));
        }
        return {finiteFloat(v[0], at + "/0"), finiteFloat(v[1], at + "/1")};
    }

    // A color: [r, g, b] or one number for gray; every component >= 0.
    glm::vec3 color(const json& parent, const std::string& where, const char* key, const glm::vec3& fallback) const {
        if (!parent.contains(key)) {
            return fallback;
        }
        const std::string at = where + "/" + key;
        const json& value = parent.at(key);
        const glm::vec3 c = value.is_number() ? glm::vec3(finiteFloat(value, at)) : vec3Value(value, at);
        if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) {
            fail(at, "color components must be >= 0");
        }
        return c;
    }

    void readCamera(const json& root, SceneDescription& scene) const;
    void readImage(const json& root, SceneDescription& scene) const;
    void readSampling(const json& image, RenderSettings& render) const;
    Mesh readLathe(const json& value, const std::string& where, const RenderSpace& space, int material,
                   const SceneDescription& scene) const;
    void readRender(const json& root, SceneDescription& scene) const;
    void readMaterials(const json& root, SceneDescription& scene);
    void readLights(const json& root, SceneDescription& scene) const;
    void readObjects(const json& root, SceneDescription& scene);
    void readEffects(const json& root, SceneDescription& scene) const;
    // The "animation" block; after the objects and lights, whose indices its tracks name.
    void readAnimation(const json& root, SceneDescription& scene) const;
    template <class Value, class ReadValue>
    Track<Value> readTrack(const json& parent, const std::string& where, const char* key, int frameCount,
                           ReadValue&& readValue) const;
    void checkAnimatedFrames(const SceneDescription& scene) const;
    TransformParts readTransformParts(const json& value, const std::string& where, const RenderSpace& space) const;
    // A procedural texture, or nullptr for an image, which is requested for `material`'s `slot`.
    std::shared_ptr<const Texture> readTexture(const json& value, const std::string& where, int material, MapSlot slot);
    void readMaps(const json& value, const std::string& where, int materialIndex, Material& material);
    Transform readTransform(const json& value, const std::string& where, const RenderSpace& space) const;
    int materialFor(const json& object, const std::string& where, SceneDescription& scene) const;
    std::string resolvePath(const std::string& path) const;

    std::unique_ptr<Object> readMesh(const json& value, const std::string& where, const std::string& type,
                                     const RenderSpace& space, SceneDescription& scene);
    NormalMapConvention normalConvention(const json& parent, const std::string& where) const;

    std::string source_;
    std::string baseFolder_;
    LoadOptions options_;
    std::vector<TextureRequest> textureRequests_;  // image maps, decoded once the objects are read
    std::vector<std::string> textureWarnings_;
};

std::string lineAndColumn(const std::string& text, std::size_t byte) {
    std::size_t line = 1;
    std::size_t column = 1;
    for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

SceneDescription SceneReader::read(const std::string& text) {
    json root;
    try {
        root = json::parse(text);
    } catch (const json::parse_error& error) {
        // nlohmann reports the byte after the offending token; its message starts with a prefix
        // "[json.exception.parse_error.101] parse error at line L, column C: " that we restate.
        std::string what = error.what();
        const std::size_t colon = what.find(": ");
        what = colon == std::string::npos ? what : what.substr(colon + 2);
        fail(lineAndColumn(text, error.byte == 0 ? 0 : error.byte - 1), "invalid JSON: " + what);
    }
    expectObject(root, "", {"camera", "image", "render", "materials", "lights", "objects", "effects", "animation"});
    SceneDescription scene;
    readCamera(root, scene);
    readImage(root, scene);
    readRender(root, scene);
    if (options_.maxLeafSize) {
        scene.tree.maxLeafSize = *options_.maxLeafSize;
    }
    if (options_.builder) {
        scene.tree.builder = *options_.builder;
    }
    if (options_.triangleTest) {
        scene.triangleTest = *options_.triangleTest;
    }
    readMaterials(root, scene);
    readLights(root, scene);
    readObjects(root, scene);
    scene.warnings.insert(scene.warnings.end(), textureWarnings_.begin(), textureWarnings_.end());
    scene.textures = loadRequestedTextures(textureRequests_, scene.scene, scene.warnings);
    readEffects(root, scene);
    readAnimation(root, scene);
    validateRenderSettings(scene.render, SettingsOrigin::sceneFile, source_);
    const auto start = std::chrono::steady_clock::now();
    scene.scene.build();
    scene.buildSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return scene;
}

void SceneReader::readCamera(const json& root, SceneDescription& scene) const {
    if (!root.contains("camera")) {
        fail("/", "missing key 'camera'");
    }
    const json& camera = root.at("camera");
    expectObject(camera, "/camera", {"eye", "look_at", "up", "fov"});
    if (!camera.contains("eye")) {
        fail("/camera", "missing key 'eye'");
    }
    scene.renderSpace.worldOrigin = dvec3Value(camera.at("eye"), "/camera/eye");
    CameraSettings& settings = scene.camera;
    settings.eye = glm::vec3(0.0f);
    if (!camera.contains("look_at")) {
        fail("/camera", "missing key 'look_at'");
    }
    settings.lookAt = point(camera, "/camera", "look_at", glm::dvec3(0.0), scene.renderSpace);
    settings.up = vec3(camera, "/camera", "up", settings.up);
    settings.fovDegrees = numberIn(camera, "/camera", "fov", settings.fovDegrees, 0.0f, 180.0f, true, true);
    scene.worldCamera = settings;
    scene.worldCamera.eye = glm::vec3(scene.renderSpace.worldOrigin);
    scene.worldCamera.lookAt = point(camera, "/camera", "look_at", glm::dvec3(0.0), RenderSpace{});
    if (const CameraDefect defect = findCameraDefect(settings)) {
        fail("/camera/" + defect.key, defect.problem);
    }
}

void SceneReader::readImage(const json& root, SceneDescription& scene) const {
    if (!root.contains("image")) {
        return;
    }
    const json& image = root.at("image");
    expectObject(image, "/image", {"width", "height", "spp", "tile", "output", "exposure", "jitter", "sampling"});
    RenderSettings& render = scene.render;
    // Sides over maxImageSide are left to validateRenderSettings, whose message says how much memory
    // the request would need.
    const long long anyInt = std::numeric_limits<int>::max();
    render.width = static_cast<int>(integer(image, "/image", "width", render.width, 1, anyInt));
    render.height = static_cast<int>(integer(image, "/image", "height", render.height, 1, anyInt));
    render.spp = static_cast<int>(integer(image, "/image", "spp", render.spp, 1, 1 << 16));
    render.tileSize = static_cast<int>(integer(image, "/image", "tile", render.tileSize, 1, maxImageSide));
    render.exposure = numberIn(image, "/image", "exposure", render.exposure, -64.0f, 64.0f, false, false);
    readSampling(image, render);
    if (image.contains("output")) {
        scene.outputPath = resolvePath(string(image, "/image", "output"));
    }
}

// image.sampling ("jittered", "regular" or "random"), or the older image.jitter (false: regular).
void SceneReader::readSampling(const json& image, RenderSettings& render) const {
    if (image.contains("sampling") && image.contains("jitter")) {
        fail("/image/jitter", "conflicts with /image/sampling; give only \"sampling\"");
    }
    if (image.contains("jitter")) {
        render.sampling = boolean(image, "/image", "jitter", true) ? Sampling::jittered : Sampling::regular;
    }
    if (image.contains("sampling")) {
        const std::string name = string(image, "/image", "sampling");
        const std::optional<Sampling> sampling = samplingFromName(name);
        if (!sampling) {
            fail("/image/sampling", "unknown sampling '" + name + "' (use 'jittered', 'regular' or 'random')" +
                                        suggestion(name, {"jittered", "regular", "random"}));
        }
        render.sampling = *sampling;
    }
}

void SceneReader::readRender(const json& root, SceneDescription& scene) const {
    if (!root.contains("render")) {
        return;
    }
    const json& render = root.at("render");
    expectObject(render, "/render", {"max_depth", "ambient", "background", "seed", "leaf_size", "bvh", "intersector"});
    RenderSettings& settings = scene.render;
    settings.maxDepth = static_cast<int>(integer(render, "/render", "max_depth", settings.maxDepth, 0, maxRecursionDepth));
    settings.ambient = color(render, "/render", "ambient", settings.ambient);
    settings.background = color(render, "/render", "background", settings.background);
    settings.seed = static_cast<std::uint64_t>(
        integer(render, "/render", "seed", 0, 0, std::numeric_limits<long long>::max()));
    scene.tree.maxLeafSize = static_cast<int>(integer(render, "/render", "leaf_size", scene.tree.maxLeafSize, 1, 1 << 20));
    if (render.contains("bvh")) {
        const std::string builder = string(render, "/render", "bvh");
        if (builder == "sah") {
            scene.tree.builder = AABBoxTree::Builder::sah;
        } else if (builder == "midpoint") {
            scene.tree.builder = AABBoxTree::Builder::midpoint;
        } else {
            fail("/render/bvh", "unknown tree builder '" + builder + "' (use 'sah' or 'midpoint')" +
                                    suggestion(builder, {"sah", "midpoint"}));
        }
    }
    if (render.contains("intersector")) {
        const std::string test = string(render, "/render", "intersector");
        if (test == "watertight") {
            scene.triangleTest = TriangleTest::watertight;
        } else if (test == "mt") {
            scene.triangleTest = TriangleTest::mollerTrumbore;
        } else {
            fail("/render/intersector", "unknown ray/triangle test '" + test + "' (use 'watertight' or 'mt')" +
                                            suggestion(test, {"watertight", "mt"}));
        }
    }
}

std::shared_ptr<const Texture> SceneReader::readTexture(const json& value, const std::string& where, int material,
                                                        MapSlot slot) {
    if (!value.is_object()) {
        fail(where, "expected an object, got " + describe(value));
    }
    const std::string type = string(value, where, "type");
    const std::vector<std::string> types = {"checkerboard", "constant", "stripes", "image"};
    const float positive = std::numeric_limits<float>::infinity();
    if (type == "checkerboard") {
        expectObject(value, where, {"type", "scale", "even", "odd"});
        const float scale = numberIn(value, where, "scale", 1.0f, 0.0f, positive, true, true);
        return std::make_shared<CheckerboardTexture>(scale, color(value, where, "even", glm::vec3(0.9f)),
                                                     color(value, where, "odd", glm::vec3(0.1f)));
    }
    if (type == "stripes") {
        expectObject(value, where, {"type", "scale", "fraction", "axis", "even", "odd"});
        const float scale = numberIn(value, where, "scale", 1.0f, 0.0f, positive, true, true);
        const float fraction = numberIn(value, where, "fraction", 0.5f, 0.0f, 1.0f, false, false);
        StripesTexture::Axis axis = StripesTexture::Axis::u;
        if (value.contains("axis")) {
            const std::string name = string(value, where, "axis");
            if (name == "v") {
                axis = StripesTexture::Axis::v;
            } else if (name != "u") {
                fail(where + "/axis", "unknown axis '" + name + "' (use 'u' or 'v')");
            }
        }
        return std::make_shared<StripesTexture>(scale, fraction, axis, color(value, where, "even", glm::vec3(0.9f)),
                                                color(value, where, "odd", glm::vec3(0.1f)));
    }
    if (type == "constant") {
        expectObject(value, where, {"type", "color"});
        return std::make_shared<ConstantTexture>(color(value, where, "color", glm::vec3(0.8f)));
    }
    if (type != "image") {
        fail(where + "/type", "unknown texture type '" + type + "'" + suggestion(type, types));
    }
    expectObject(value, where, {"type", "file", "wrap", "scale", "offset", "color_space"});
    TextureRequest request;
    request.material = material;
    request.slot = slot;
    request.written = string(value, where, "file");
    request.source = source_;
    request.where = where + "/file";
    request.required = true;
    bool ignoredCase = false;
    request.path = findTextureFile(baseFolder_, request.written, ignoredCase);
    if (request.path.empty()) {
        fail(where + "/file", "texture file '" + request.written + "' not found (relative to " +
                                  (baseFolder_.empty() ? std::string("the current folder") : "'" + baseFolder_ + "'") + ")");
    }
    if (ignoredCase) {
        textureWarnings_.push_back(source_ + ": " + where + "/file: texture '" + request.written + "' not found; using '" +
                                   request.path + "', whose name matches when letter case is ignored");
    }
    request.mapping.scale = numberOrPair(value, where, "scale", 1.0f);
    if (request.mapping.scale.x == 0.0f || request.mapping.scale.y == 0.0f) {
        fail(where + "/scale", "must not be zero");
    }
    request.mapping.offset = numberOrPair(value, where, "offset", 0.0f);
    if (value.contains("wrap")) {
        const std::string wrap = string(value, where, "wrap");
        if (wrap == "clamp") {
            request.mapping.wrap = WrapMode::clamp;
        } else if (wrap != "repeat") {
            fail(where + "/wrap", "unknown wrap mode '" + wrap + "' (use 'repeat' or 'clamp')" +
                                      suggestion(wrap, {"repeat", "clamp"}));
        }
    }
    request.space = defaultColorSpace(slot);
    if (value.contains("color_space")) {
        const std::string space = string(value, where, "color_space");
        if (space == "srgb") {
            request.space = ColorSpace::srgb;
        } else if (space == "linear") {
            request.space = ColorSpace::linear;
        } else {
            fail(where + "/color_space", "unknown color space '" + space + "' (use 'srgb' or 'linear')" +
                                             suggestion(space, {"srgb", "linear"}));
        }
    }
    textureRequests_.push_back(std::move(request));
    return nullptr;
}

NormalMapConvention SceneReader::normalConvention(const json& parent, const std::string& where) const {
    if (!parent.contains("normal_convention")) {
        return NormalMapConvention::opengl;
    }
    const std::string name = string(parent, where, "normal_convention");
    if (name == "opengl") {
        return NormalMapConvention::opengl;
    }
    if (name != "directx") {
        fail(where + "/normal_convention", "unknown normal map convention '" + name + "' (use 'opengl' or 'directx')" +
                                               suggestion(name, {"opengl", "directx"}));
    }
    return NormalMapConvention::directx;
}

void SceneReader::readMaps(const json& value, const std::string& where, int materialIndex, Material& material) {
    // The scene file's keys for each map; "texture" is the diffuse map.
    const std::pair<const char*, MapSlot> keys[] = {
        {"texture", MapSlot::diffuse},      {"ao", MapSlot::ambientOcclusion}, {"specular_map", MapSlot::specular},
        {"shininess_map", MapSlot::shininess}, {"normal", MapSlot::normal},    {"bump", MapSlot::bump},
        {"opacity", MapSlot::opacity},
    };
    for (const auto& [key, slot] : keys) {
        if (value.contains(key)) {
            mapOf(material, slot) = readTexture(value.at(key), where + "/" + key, materialIndex, slot);
            const json& texture = value.at(key);
            mapFileOf(material.maps, slot) = texture.contains("file") ? texture.at("file").get<std::string>()
                                                                      : texture.at("type").get<std::string>() + " texture";
        }
    }
    // roughness: a number sets the exponent once; a texture sets it per hit.
    if (value.contains("roughness")) {
        const json& roughness = value.at("roughness");
        if (roughness.is_number()) {
            if (value.contains("shininess")) {
                fail(where + "/roughness", "give either 'roughness' or 'shininess', not both");
            }
            material.shininess = blinnPhongExponent(numberIn(value, where, "roughness", 0.5f, 0.0f, 1.0f, false, false));
        } else {
            material.roughnessMap = readTexture(roughness, where + "/roughness", materialIndex, MapSlot::roughness);
            material.maps.roughness = "roughness";
        }
    }
    material.bumpScale = number(value, where, "bump_scale", material.bumpScale);
    material.normalConvention = normalConvention(value, where);
}

void SceneReader::readMaterials(const json& root, SceneDescription& scene) {
    if (!root.contains("materials")) {
        return;
    }
    const json& materials = root.at("materials");
    if (!materials.is_object()) {
        fail("/materials", "expected an object of named materials, got " + describe(materials));
    }
    for (const auto& item : materials.items()) {
        const std::string where = "/materials/" + item.key();
        const json& value = item.value();
        expectObject(value, where, {"ambient", "diffuse", "specular", "shininess", "reflectivity", "transparency",
                                    "ior", "texture", "emission", "ao", "specular_map", "shininess_map", "roughness",
                                    "normal", "normal_convention", "bump", "bump_scale", "opacity"});
        Material material;
        material.name = item.key();
        material.ambient = color(value, where, "ambient", material.ambient);
        material.diffuse = color(value, where, "diffuse", material.diffuse);
        material.specular = color(value, where, "specular", material.specular);
        material.shininess = numberIn(value, where, "shininess", material.shininess, 0.0f, 1e6f, false, false);
        material.reflectivity = numberIn(value, where, "reflectivity", 0.0f, 0.0f, 1.0f, false, false);
        material.transparency = numberIn(value, where, "transparency", 0.0f, 0.0f, 1.0f, false, false);
        material.ior = numberIn(value, where, "ior", material.ior, 0.0f, 100.0f, true, false);
        if (material.reflectivity + material.transparency > 1.0f) {
            fail(where, "reflectivity + transparency must be <= 1");
        }
        material.emission = color(value, where, "emission", material.emission);
        readMaps(value, where, static_cast<int>(scene.scene.materials().size()), material);
        scene.scene.addMaterial(std::move(material));
    }
}

void SceneReader::readEffects(const json& root, SceneDescription& scene) const {
    if (!root.contains("effects")) {
        return;
    }
    const json& effects = root.at("effects");
    expectObject(effects, "/effects", effectNames());
    for (const Effect effect : allEffects) {
        if (!boolean(effects, "/effects", effectName(effect), true)) {
            const std::string problem = effectModeProblem(effect, EffectMode::off);
            if (!problem.empty()) {
                fail(std::string("/effects/") + effectName(effect), problem);
            }
            scene.effects[static_cast<std::size_t>(effect)] = {EffectMode::off, "the scene file"};
        }
    }
}

void SceneReader::readLights(const json& root, SceneDescription& scene) const {
    if (!root.contains("lights")) {
        return;
    }
    const json& lights = root.at("lights");
    if (!lights.is_array()) {
        fail("/lights", "expected an array, got " + describe(lights));
    }
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const std::string where = "/lights/" + std::to_string(i);
        const json& value = lights[i];
        expectObject(value, where, {"type", "position", "color", "intensity"});
        if (value.contains("type")) {
            const std::string type = string(value, where, "type");
            if (type != "point") {
                fail(where + "/type", "unknown light type '" + type + "'" + suggestion(type, {"point"}));
            }
        }
        PointLight light;
        if (!value.contains("position")) {
            fail(where, "missing key 'position'");
        }
        light.position = point(value, where, "position", glm::dvec3(0.0), scene.renderSpace);
        light.color = color(value, where, "color", light.color);
        light.intensity = numberIn(value, where, "intensity", light.intensity, 0.0f,
                                   std::numeric_limits<float>::infinity(), false, true);
        scene.scene.addLight(light);
    }
}

Transform SceneReader::readTransform(const json& value, const std::string& where, const RenderSpace& space) const {
    return readTransformParts(value, where, space).toTransform();
}

// worldFromLocal = translate * rotate * scale, so renderFromLocal differs only in its translation.
TransformParts SceneReader::readTransformParts(const json& value, const std::string& where,
                                               const RenderSpace& space) const {
    expectObject(value, where, {"translate", "rotate", "scale"});
    const glm::vec3 translate = point(value, where, "translate", glm::dvec3(0.0), space);
    const glm::vec3 rotate = vec3(value, where, "rotate", glm::vec3(0.0f));
    glm::vec3 scale(1.0f);
    if (value.contains("scale")) {
        const json& s = value.at("scale");
        scale = s.is_number() ? glm::vec3(finiteFloat(s, where + "/scale")) : vec3Value(s, where + "/scale");
        if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f) {
            fail(where + "/scale", "must not be zero on any axis");
        }
    }
    return {translate, rotate, scale};
}

template <class Value, class ReadValue>
Track<Value> SceneReader::readTrack(const json& parent, const std::string& where, const char* key, int frameCount,
                                    ReadValue&& readValue) const {
    if (!parent.contains(key)) {
        return {};
    }
    const std::string at = where + "/" + key;
    const json& track = parent.at(key);
    expectObject(track, at, {"interpolation", "keys"});
    Interpolation interpolation = Interpolation::linear;
    if (track.contains("interpolation")) {
        const std::string name = string(track, at, "interpolation");
        if (!findInterpolation(name, interpolation)) {
            fail(at + "/interpolation", "unknown interpolation '" + name + "' (use linear, catmull_rom or ease)" +
                                            suggestion(name, interpolationNames()));
        }
    }
    if (!track.contains("keys")) {
        fail(at, "missing key 'keys'");
    }
    const json& keys = track.at("keys");
    if (!keys.is_array() || keys.empty()) {
        fail(at + "/keys", "expected a non-empty array of keys, got " +
                               (keys.is_array() ? std::string("an empty array") : describe(keys)));
    }
    std::vector<Keyframe<Value>> keyframes;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        const std::string keyAt = at + "/keys/" + std::to_string(i);
        expectObject(keys[i], keyAt, {"frame", "value"});
        if (!keys[i].contains("frame")) {
            fail(keyAt, "missing key 'frame'");
        }
        if (!keys[i].contains("value")) {
            fail(keyAt, "missing key 'value'");
        }
        Keyframe<Value> keyframe;
        keyframe.frame = numberIn(keys[i], keyAt, "frame", 1.0f, 1.0f, static_cast<float>(frameCount), false, false);
        if (!keyframes.empty() && !(keyframe.frame > keyframes.back().frame)) {
            std::ostringstream previous;
            previous << keyframes.back().frame;
            fail(keyAt + "/frame", "must be greater than the previous key's frame " + previous.str());
        }
        keyframe.value = readValue(keys[i], keyAt);
        keyframes.push_back(keyframe);
    }
    return Track<Value>(std::move(keyframes), interpolation);
}

void SceneReader::readAnimation(const json& root, SceneDescription& scene) const {
    if (!root.contains("animation")) {
        return;
    }
    const json& block = root.at("animation");
    expectObject(block, "/animation", {"frames", "fps", "camera", "objects", "lights"});
    if (!block.contains("frames")) {
        fail("/animation", "missing key 'frames'");
    }
    Animation& animation = scene.animation;
    animation.frameCount = static_cast<int>(integer(block, "/animation", "frames", 0, 1, maxAnimationFrames));
    animation.fps = numberIn(block, "/animation", "fps", 24.0f, 0.0f, 1000.0f, true, false);
    const int frames = animation.frameCount;

    const auto vec3Key = [&](const json& key, const std::string& at) { return vec3Value(key.at("value"), at + "/value"); };
    // Keyed positions (eye, look_at, translate, light position) are world positions, read into
    // render space like the still ones.
    const auto positionKey = [&](const json& key, const std::string& at) {
        return point(key, at, "value", glm::dvec3(0.0), scene.renderSpace);
    };
    const auto numberKey = [&](const json& key, const std::string& at) { return finiteFloat(key.at("value"), at + "/value"); };
    const auto colorKey = [&](const json& key, const std::string& at) { return color(key, at, "value", glm::vec3(0.0f)); };
    const auto scaleKey = [&](const json& key, const std::string& at) {
        const json& s = key.at("value");
        return s.is_number() ? glm::vec3(finiteFloat(s, at + "/value")) : vec3Value(s, at + "/value");
    };

    if (block.contains("camera")) {
        const json& camera = block.at("camera");
        expectObject(camera, "/animation/camera", {"eye", "look_at", "up", "fov"});
        animation.camera.eye = readTrack<glm::vec3>(camera, "/animation/camera", "eye", frames, positionKey);
        animation.camera.lookAt = readTrack<glm::vec3>(camera, "/animation/camera", "look_at", frames, positionKey);
        animation.camera.up = readTrack<glm::vec3>(camera, "/animation/camera", "up", frames, vec3Key);
        animation.camera.fovDegrees = readTrack<float>(camera, "/animation/camera", "fov", frames, numberKey);
    }

    // Which array entry names which object or light, each at most once.
    const auto readTargets = [&](const char* arrayKey, const char* indexKey, std::size_t available,
                                 const std::vector<std::string>& allowed, auto&& readOne) {
        if (!block.contains(arrayKey)) {
            return;
        }
        const std::string at = std::string("/animation/") + arrayKey;
        const json& entries = block.at(arrayKey);
        if (!entries.is_array()) {
            fail(at, "expected an array, got " + describe(entries));
        }
        std::vector<std::string> seen(available);
        for (std::size_t i = 0; i < entries.size(); ++i) {
            const std::string entryAt = at + "/" + std::to_string(i);
            expectObject(entries[i], entryAt, allowed);
            if (!entries[i].contains(indexKey)) {
                fail(entryAt, std::string("missing key '") + indexKey + "'");
            }
            if (available == 0) {
                fail(entryAt + "/" + indexKey, std::string("the scene has no ") + arrayKey + " to animate");
            }
            const auto index = static_cast<std::size_t>(
                integer(entries[i], entryAt, indexKey, 0, 0, static_cast<long long>(available) - 1));
            if (!seen[index].empty()) {
                fail(entryAt + "/" + indexKey, std::string(indexKey) + " " + std::to_string(index) +
                                                   " is animated already by " + seen[index]);
            }
            seen[index] = entryAt;
            readOne(entries[i], entryAt, index);
        }
    };

    const json noTransform = json::object();
    readTargets("objects", "object", scene.scene.objects().size(), {"object", "translate", "rotate", "scale"},
                [&](const json& entry, const std::string& at, std::size_t index) {
                    ObjectTracks tracks;
                    tracks.object = index;
                    const json& object = root.at("objects")[index];
                    const bool placed = object.contains("transform");
                    // Without a file transform the still placement is the identity in world
                    // space, which is a translation by -eye in render space (see readObjects).
                    tracks.still = readTransformParts(placed ? object.at("transform") : noTransform,
                                                      "/objects/" + std::to_string(index) + "/transform",
                                                      scene.renderSpace);
                    tracks.translate = readTrack<glm::vec3>(entry, at, "translate", frames, positionKey);
                    tracks.rotateDegrees = readTrack<glm::vec3>(entry, at, "rotate", frames, vec3Key);
                    tracks.scale = readTrack<glm::vec3>(entry, at, "scale", frames, scaleKey);
                    animation.objects.push_back(std::move(tracks));
                });
    readTargets("lights", "light", scene.scene.lights().size(), {"light", "position", "color", "intensity"},
                [&](const json& entry, const std::string& at, std::size_t index) {
                    LightTracks tracks;
                    tracks.light = index;
                    tracks.position = readTrack<glm::vec3>(entry, at, "position", frames, positionKey);
                    tracks.color = readTrack<glm::vec3>(entry, at, "color", frames, colorKey);
                    tracks.intensity = readTrack<float>(entry, at, "intensity", frames, numberKey);
                    animation.lights.push_back(std::move(tracks));
                });
    checkAnimatedFrames(scene);
}

// Keys can each be valid while the curve between them is not: a camera that passes through its
// look_at point, a scale that crosses zero, a Catmull-Rom overshoot that takes an intensity below
// zero. Every whole frame is checked, so that a render never meets one.
void SceneReader::checkAnimatedFrames(const SceneDescription& scene) const {
    const Animation& animation = scene.animation;
    for (int frame = 1; frame <= animation.frameCount; ++frame) {
        const std::string when = " at frame " + std::to_string(frame);
        if (const CameraDefect defect = findCameraDefect(animation.cameraAt(frame, scene.camera))) {
            fail("/animation/camera", "the camera's " + defect.key + " " + defect.problem + when);
        }
        for (std::size_t i = 0; i < animation.objects.size(); ++i) {
            const glm::vec3 scale = animation.objects[i].at(frame).scale;
            if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f) {
                fail("/animation/objects/" + std::to_string(i) + "/scale", "is zero on an axis" + when);
            }
        }
        for (std::size_t i = 0; i < animation.lights.size(); ++i) {
            const LightTracks& tracks = animation.lights[i];
            const std::string at = "/animation/lights/" + std::to_string(i);
            if (!tracks.intensity.empty() && !(tracks.intensity.at(frame) >= 0.0f)) {
                fail(at + "/intensity", "goes below 0" + when + " (a Catmull-Rom overshoot? try ease)");
            }
            if (!tracks.color.empty()) {
                const glm::vec3 c = tracks.color.at(frame);
                if (!(c.x >= 0.0f && c.y >= 0.0f && c.z >= 0.0f)) {
                    fail(at + "/color", "goes below 0" + when + " (a Catmull-Rom overshoot? try ease)");
                }
            }
        }
    }
}

int SceneReader::materialFor(const json& object, const std::string& where, SceneDescription& scene) const {
    if (!object.contains("material")) {
        // Objects without a material share one plain diffuse material.
        const int existing = scene.scene.findMaterial("");
        return existing >= 0 ? existing : scene.scene.addMaterial(Material{});
    }
    const std::string name = string(object, where, "material");
    const int index = scene.scene.findMaterial(name);
    if (index < 0 || name.empty()) {
        std::vector<std::string> names;
        for (const Material& material : scene.scene.materials()) {
            if (!material.name.empty()) {
                names.push_back(material.name);
            }
        }
        fail(where + "/material", "unknown material '" + name + "'" + suggestion(name, names));
    }
    return index;
}

// Which of the file's `count` objects the animation block moves. Lenient: entries that are not
// well formed are left to readAnimation, which reports them.
std::vector<bool> animatedObjects(const json& root, std::size_t count) {
    std::vector<bool> animated(count, false);
    if (!root.contains("animation") || !root.at("animation").is_object() ||
        !root.at("animation").contains("objects") || !root.at("animation").at("objects").is_array()) {
        return animated;
    }
    for (const json& entry : root.at("animation").at("objects")) {
        if (entry.is_object() && entry.contains("object") && entry.at("object").is_number_integer()) {
            const long long index = entry.at("object").get<long long>();
            if (index >= 0 && static_cast<std::size_t>(index) < count) {
                animated[static_cast<std::size_t>(index)] = true;
            }
        }
    }
    return animated;
}

void SceneReader::readObjects(const json& root, SceneDescription& scene) {
    if (!root.contains("objects")) {
        return;
    }
    const json& objects = root.at("objects");
    if (!objects.is_array()) {
        fail("/objects", "expected an array, got " + describe(objects));
    }
    checkGeneratedMeshesFit(objects);
    const std::vector<std::string> types = {"sphere", "plane", "cone", "mesh", "icosphere", "cube", "grid", "lathe"};
    const std::vector<bool> animated = animatedObjects(root, objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const std::string where = "/objects/" + std::to_string(i);
        const json& value = objects[i];
        if (!value.is_object()) {
            fail(where, "expected an object, got " + describe(value));
        }
        const std::string type = string(value, where, "type");
        // Without a transform an object's positions are world positions; with one they are its own
        // (local) positions, and the transform carries them into render space. An animated object
        // is placed by a transform at every frame, so its positions stay local too.
        const bool transformed = value.contains("transform") || animated[i];
        const RenderSpace space = transformed ? RenderSpace{} : scene.renderSpace;
        std::unique_ptr<Object> object;
        if (type == "sphere") {
            expectObject(value, where, {"type", "material", "transform", "center", "radius"});
            object = std::make_unique<Sphere>(
                point(value, where, "center", glm::dvec3(0.0), space),
                numberIn(value, where, "radius", 1.0f, 0.0f, std::numeric_limits<float>::infinity(), true, true));
        } else if (type == "plane") {
            expectObject(value, where, {"type", "material", "transform", "point", "normal"});
            const glm::vec3 normal = vec3(value, where, "normal", glm::vec3(0.0f, 1.0f, 0.0f));
            if (!(glm::dot(normal, normal) > 0.0f)) {
                fail(where + "/normal", "must not be zero");
            }
            object = std::make_unique<Plane>(point(value, where, "point", glm::dvec3(0.0), space), normal);
        } else if (type == "cone") {
            expectObject(value, where, {"type", "material", "transform", "center", "axis", "radius", "height"});
            const glm::vec3 axis = vec3(value, where, "axis", glm::vec3(0.0f, 1.0f, 0.0f));
            if (!(glm::dot(axis, axis) > 0.0f)) {
                fail(where + "/axis", "must not be zero");
            }
            const float positive = std::numeric_limits<float>::infinity();
            object = std::make_unique<Cone>(point(value, where, "center", glm::dvec3(0.0), space), axis,
                                            numberIn(value, where, "radius", 1.0f, 0.0f, positive, true, true),
                                            numberIn(value, where, "height", 1.0f, 0.0f, positive, true, true));
        } else if (type == "mesh" || type == "icosphere" || type == "cube" || type == "grid" ||
                   type == "lathe") {
            object = readMesh(value, where, type, space, scene);
        } else {
            fail(where + "/type", "unknown object type '" + type + "'" + suggestion(type, types));
        }
        if (type != "mesh") {
            object->setMaterialIndex(materialFor(value, where, scene));
        }
        if (transformed) {
            object->setTransform(readTransform(value.contains("transform") ? value.at("transform") : json::object(),
                                               where + "/transform", scene.renderSpace));
        }
        scene.scene.addObject(std::move(object));
    }
}

std::unique_ptr<Object> SceneReader::readMesh(const json& value, const std::string& where, const std::string& type,
                                              const RenderSpace& space, SceneDescription& scene) {
    const float positive = std::numeric_limits<float>::infinity();
    Mesh mesh;
    bool cull = false;
    if (type == "mesh") {
        expectObject(value, where,
                     {"type", "material", "transform", "file", "smooth", "cull_backfaces", "normal_convention"});
        ObjOptions obj;
        obj.textureRequests = &textureRequests_;
        obj.normalConvention = normalConvention(value, where);
        obj.smooth = boolean(value, where, "smooth", false);
        if (value.contains("material")) {
            obj.materialOverride = materialFor(value, where, scene);
        }
        cull = boolean(value, where, "cull_backfaces", false);
        const int fallback = obj.materialOverride >= 0 ? obj.materialOverride : materialFor(json::object(), where, scene);
        obj.memory = memoryBudget();
        obj.trianglesBefore = scene.scene.triangleCount();
        mesh = loadObj(resolvePath(string(value, where, "file")), obj, fallback, scene.scene, scene.warnings);
        for (glm::vec3& position : mesh.positions) {
            position = space.fromWorld(glm::dvec3(position));
            if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z)) {
                fail(where + "/file", "a vertex is too far from the camera's eye to be represented in single precision");
            }
        }
    } else {
        const int material = materialFor(value, where, scene);
        if (type == "icosphere") {
            expectObject(value, where, {"type", "material", "transform", "center", "radius", "subdivisions", "smooth",
                                        "cull_backfaces"});
            const auto subdivisions = static_cast<int>(integer(value, where, "subdivisions", 3, 0, 10));
            checkFits(20ull << (2 * subdivisions), where, scene);  // 20 * 4^subdivisions
            mesh = makeIcosphere(subdivisions,
                                 point(value, where, "center", glm::dvec3(0.0), space),
                                 numberIn(value, where, "radius", 1.0f, 0.0f, positive, true, true),
                                 boolean(value, where, "smooth", true), material);
        } else if (type == "cube") {
            expectObject(value, where, {"type", "material", "transform", "center", "size", "cull_backfaces"});
            glm::vec3 size(1.0f);
            if (value.contains("size")) {
                const json& s = value.at("size");
                size = s.is_number() ? glm::vec3(finiteFloat(s, where + "/size")) : vec3Value(s, where + "/size");
                if (!(size.x > 0.0f && size.y > 0.0f && size.z > 0.0f)) {
                    fail(where + "/size", "must be > 0 on every axis");
                }
            }
            checkFits(12, where, scene);
            mesh = makeCube(point(value, where, "center", glm::dvec3(0.0), space), size, material);
        } else if (type == "lathe") {
            mesh = readLathe(value, where, space, material, scene);
        } else {
            expectObject(value, where, {"type", "material", "transform", "center", "size", "cells", "cull_backfaces"});
            const glm::vec2 size = numberOrPair(value, where, "size", 1.0f);
            const glm::vec2 cells = numberOrPair(value, where, "cells", 1.0f);
            if (!(size.x > 0.0f && size.y > 0.0f)) {
                fail(where + "/size", "must be > 0");
            }
            if (!(cells.x >= 1.0f && cells.y >= 1.0f && cells.x <= 4096.0f && cells.y <= 4096.0f) ||
                cells.x != std::floor(cells.x) || cells.y != std::floor(cells.y)) {
                fail(where + "/cells", "must be whole numbers in [1, 4096]");
            }
            checkFits(2ull * static_cast<std::uint64_t>(cells.x) * static_cast<std::uint64_t>(cells.y), where, scene);
            mesh = makeGrid(point(value, where, "center", glm::dvec3(0.0), space), size.x, size.y, static_cast<int>(cells.x),
                            static_cast<int>(cells.y), material);
        }
        cull = boolean(value, where, "cull_backfaces", false);
    }
    const auto start = std::chrono::steady_clock::now();
    auto soup = std::make_unique<TriangleSoup>(std::move(mesh), scene.tree, cull, scene.triangleTest);
    scene.buildSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return soup;
}

Mesh SceneReader::readLathe(const json& value, const std::string& where, const RenderSpace& space,
                             int material, const SceneDescription& scene) const {
    expectObject(value, where, {"type", "material", "transform", "center", "profile", "segments", "smooth",
                                "cull_backfaces"});
    if (!value.contains("profile")) {
        fail(where, "missing key 'profile'");
    }
    const json& list = value.at("profile");
    const std::string at = where + "/profile";
    if (!list.is_array() || list.size() < 2) {
        fail(at, "expected an array of at least 2 [r, y] points, got " + describe(list));
    }
    std::vector<glm::vec2> profile;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string pointAt = at + "/" + std::to_string(i);
        const json& point = list[i];
        if (!point.is_array() || point.size() != 2) {
            fail(pointAt, "expected an [r, y] pair, got " + describe(point));
        }
        const glm::vec2 p(finiteFloat(point[0], pointAt + "/0"), finiteFloat(point[1], pointAt + "/1"));
        if (p.x < 0.0f) {
            fail(pointAt + "/0", "the radius must be >= 0");
        }
        if (!profile.empty() && p == profile.back()) {
            fail(pointAt, "repeats the point before it");
        }
        profile.push_back(p);
    }
    const int segments = static_cast<int>(integer(value, where, "segments", 32, 3, 4096));
    checkFits(2ull * (profile.size() - 1) * static_cast<std::uint64_t>(segments), where, scene);  // two per quad
    return makeLathe(profile, segments, point(value, where, "center", glm::dvec3(0.0), space),
                     boolean(value, where, "smooth", true), material);
}

std::string SceneReader::resolvePath(const std::string& path) const {
    const fs::path p(path);
    if (p.is_absolute() || baseFolder_.empty()) {
        return p.string();
    }
    return (fs::path(baseFolder_) / p).lexically_normal().string();
}

}  // namespace

SceneDescription loadSceneText(const std::string& text, const std::string& sourceName,
                               const std::string& baseFolder, const LoadOptions& options) {
    return SceneReader(sourceName, baseFolder, options).read(text);
}

SceneDescription loadSceneFile(const std::string& path, const LoadOptions& options) {
    return loadSceneText(readInputFile(path, sceneFileInput), path, fs::path(path).parent_path().string(), options);
}

}  // namespace tessera
