#include "tessera/SceneLoader.hpp"

#include "tessera/Cone.hpp"
#include "tessera/Image.hpp"
#include "tessera/MeshGenerator.hpp"
#include "tessera/ObjLoader.hpp"
#include "tessera/Plane.hpp"
#include "tessera/Sphere.hpp"
#include "tessera/TriangleSoup.hpp"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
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

    glm::vec3 vec3(const json& parent, const std::string& where, const char* key, const glm::vec3& fallback) const {
        return parent.contains(key) ? vec3Value(parent.at(key), where + "/" + key) : fallback;
    }

    glm::vec3 requiredVec3(const json& parent, const std::string& where, const char* key) const {
        if (!parent.contains(key)) {
            fail(where, std::string("missing key '") + key + "'");
        }
        return vec3Value(parent.at(key), where + "/" + key);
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
    void readRender(const json& root, SceneDescription& scene) const;
    void readMaterials(const json& root, SceneDescription& scene);
    void readLights(const json& root, SceneDescription& scene) const;
    void readObjects(const json& root, SceneDescription& scene);
    void readEffects(const json& root, SceneDescription& scene) const;
    // A procedural texture, or nullptr for an image, which is requested for `material`'s `slot`.
    std::shared_ptr<const Texture> readTexture(const json& value, const std::string& where, int material, MapSlot slot);
    void readMaps(const json& value, const std::string& where, int materialIndex, Material& material);
    Transform readTransform(const json& value, const std::string& where) const;
    int materialFor(const json& object, const std::string& where, SceneDescription& scene) const;
    std::string resolvePath(const std::string& path) const;

    std::unique_ptr<Object> readMesh(const json& value, const std::string& where, const std::string& type,
                                     SceneDescription& scene);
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
    expectObject(root, "", {"camera", "image", "render", "materials", "lights", "objects", "effects"});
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
    CameraSettings& settings = scene.camera;
    settings.eye = requiredVec3(camera, "/camera", "eye");
    settings.lookAt = requiredVec3(camera, "/camera", "look_at");
    settings.up = vec3(camera, "/camera", "up", settings.up);
    settings.fovDegrees = numberIn(camera, "/camera", "fov", settings.fovDegrees, 0.0f, 180.0f, true, true);
    const glm::vec3 view = settings.lookAt - settings.eye;
    if (!(glm::dot(view, view) > 0.0f)) {
        fail("/camera/look_at", "must differ from eye");
    }
    if (!(glm::dot(settings.up, settings.up) > 0.0f)) {
        fail("/camera/up", "must not be zero");
    }
    // The sine of the angle between view and up; below 1e-6 (2e-4 degrees) the camera's right axis
    // is lost to float rounding and the image orientation is undefined.
    const float sine = glm::length(glm::cross(glm::normalize(view), glm::normalize(settings.up)));
    if (!(sine > 1e-6f)) {
        fail("/camera/up", "is parallel to the view direction (look_at - eye); choose an up that is not");
    }
}

void SceneReader::readImage(const json& root, SceneDescription& scene) const {
    if (!root.contains("image")) {
        return;
    }
    const json& image = root.at("image");
    expectObject(image, "/image", {"width", "height", "spp", "tile", "output", "exposure", "jitter"});
    RenderSettings& render = scene.render;
    render.width = static_cast<int>(integer(image, "/image", "width", render.width, 1, maxImageSide));
    render.height = static_cast<int>(integer(image, "/image", "height", render.height, 1, maxImageSide));
    render.spp = static_cast<int>(integer(image, "/image", "spp", render.spp, 1, 1 << 16));
    render.tileSize = static_cast<int>(integer(image, "/image", "tile", render.tileSize, 1, maxImageSide));
    render.exposure = numberIn(image, "/image", "exposure", render.exposure, -64.0f, 64.0f, false, false);
    render.jitter = boolean(image, "/image", "jitter", render.jitter);
    if (image.contains("output")) {
        scene.outputPath = resolvePath(string(image, "/image", "output"));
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
        light.position = requiredVec3(value, where, "position");
        light.color = color(value, where, "color", light.color);
        light.intensity = numberIn(value, where, "intensity", light.intensity, 0.0f,
                                   std::numeric_limits<float>::infinity(), false, true);
        scene.scene.addLight(light);
    }
}

Transform SceneReader::readTransform(const json& value, const std::string& where) const {
    expectObject(value, where, {"translate", "rotate", "scale"});
    const glm::vec3 translate = vec3(value, where, "translate", glm::vec3(0.0f));
    const glm::vec3 rotate = vec3(value, where, "rotate", glm::vec3(0.0f));
    glm::vec3 scale(1.0f);
    if (value.contains("scale")) {
        const json& s = value.at("scale");
        scale = s.is_number() ? glm::vec3(finiteFloat(s, where + "/scale")) : vec3Value(s, where + "/scale");
        if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f) {
            fail(where + "/scale", "must not be zero on any axis");
        }
    }
    return Transform::fromComponents(translate, rotate, scale);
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

void SceneReader::readObjects(const json& root, SceneDescription& scene) {
    if (!root.contains("objects")) {
        return;
    }
    const json& objects = root.at("objects");
    if (!objects.is_array()) {
        fail("/objects", "expected an array, got " + describe(objects));
    }
    const std::vector<std::string> types = {"sphere", "plane", "cone", "mesh", "icosphere", "cube", "grid"};
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const std::string where = "/objects/" + std::to_string(i);
        const json& value = objects[i];
        if (!value.is_object()) {
            fail(where, "expected an object, got " + describe(value));
        }
        const std::string type = string(value, where, "type");
        std::unique_ptr<Object> object;
        if (type == "sphere") {
            expectObject(value, where, {"type", "material", "transform", "center", "radius"});
            object = std::make_unique<Sphere>(
                vec3(value, where, "center", glm::vec3(0.0f)),
                numberIn(value, where, "radius", 1.0f, 0.0f, std::numeric_limits<float>::infinity(), true, true));
        } else if (type == "plane") {
            expectObject(value, where, {"type", "material", "transform", "point", "normal"});
            const glm::vec3 normal = vec3(value, where, "normal", glm::vec3(0.0f, 1.0f, 0.0f));
            if (!(glm::dot(normal, normal) > 0.0f)) {
                fail(where + "/normal", "must not be zero");
            }
            object = std::make_unique<Plane>(vec3(value, where, "point", glm::vec3(0.0f)), normal);
        } else if (type == "cone") {
            expectObject(value, where, {"type", "material", "transform", "center", "axis", "radius", "height"});
            const glm::vec3 axis = vec3(value, where, "axis", glm::vec3(0.0f, 1.0f, 0.0f));
            if (!(glm::dot(axis, axis) > 0.0f)) {
                fail(where + "/axis", "must not be zero");
            }
            const float positive = std::numeric_limits<float>::infinity();
            object = std::make_unique<Cone>(vec3(value, where, "center", glm::vec3(0.0f)), axis,
                                            numberIn(value, where, "radius", 1.0f, 0.0f, positive, true, true),
                                            numberIn(value, where, "height", 1.0f, 0.0f, positive, true, true));
        } else if (type == "mesh" || type == "icosphere" || type == "cube" || type == "grid") {
            object = readMesh(value, where, type, scene);
        } else {
            fail(where + "/type", "unknown object type '" + type + "'" + suggestion(type, types));
        }
        if (type != "mesh") {
            object->setMaterialIndex(materialFor(value, where, scene));
        }
        if (value.contains("transform")) {
            object->setTransform(readTransform(value.at("transform"), where + "/transform"));
        }
        scene.scene.addObject(std::move(object));
    }
}

std::unique_ptr<Object> SceneReader::readMesh(const json& value, const std::string& where, const std::string& type,
                                              SceneDescription& scene) {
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
        mesh = loadObj(resolvePath(string(value, where, "file")), obj, fallback, scene.scene, scene.warnings);
    } else {
        const int material = materialFor(value, where, scene);
        if (type == "icosphere") {
            expectObject(value, where, {"type", "material", "transform", "center", "radius", "subdivisions", "smooth",
                                        "cull_backfaces"});
            mesh = makeIcosphere(static_cast<int>(integer(value, where, "subdivisions", 3, 0, 10)),
                                 vec3(value, where, "center", glm::vec3(0.0f)),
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
            mesh = makeCube(vec3(value, where, "center", glm::vec3(0.0f)), size, material);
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
            mesh = makeGrid(vec3(value, where, "center", glm::vec3(0.0f)), size.x, size.y, static_cast<int>(cells.x),
                            static_cast<int>(cells.y), material);
        }
        cull = boolean(value, where, "cull_backfaces", false);
    }
    const auto start = std::chrono::steady_clock::now();
    auto soup = std::make_unique<TriangleSoup>(std::move(mesh), scene.tree, cull, scene.triangleTest);
    scene.buildSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return soup;
}

std::string SceneReader::resolvePath(const std::string& path) const {
    const fs::path p(path);
    if (p.is_absolute() || baseFolder_.empty()) {
        return p.string();
    }
    return (fs::path(baseFolder_) / p).lexically_normal().string();
}

}  // namespace

void validateRenderSettings(const RenderSettings& settings, SettingsOrigin origin, const std::string& sceneName) {
    const bool fromFile = origin == SettingsOrigin::sceneFile;
    const auto complain = [&](const char* sceneKey, const char* flag, const std::string& what) {
        if (fromFile) {
            throw inputError(sceneName, sceneKey, what);
        }
        throw usageError(std::string(flag) + ": " + what);
    };
    const ExitCode code = fromFile ? ExitCode::badInput : ExitCode::usage;
    try {
        checkImageSize(settings.width, settings.height, code);
    } catch (const Error& error) {
        complain("/image", "--width/--height", error.what());
    }
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(settings.spp))));
    if (settings.spp < 1 || side * side != settings.spp) {
        const int below = std::max(1, static_cast<int>(std::floor(std::sqrt(static_cast<double>(std::max(1, settings.spp))))));
        complain("/image/spp", "--spp",
                 "must be a perfect square (an n x n grid per pixel), got " + std::to_string(settings.spp) + "; try " +
                     std::to_string(below * below) + " or " + std::to_string((below + 1) * (below + 1)));
    }
    if (settings.tileSize < 1) {
        complain("/image/tile", "--tile", "must be >= 1, got " + std::to_string(settings.tileSize));
    }
    if (settings.maxDepth < 0 || settings.maxDepth > maxRecursionDepth) {
        complain("/render/max_depth", "--max-depth",
                 "must be in [0, " + std::to_string(maxRecursionDepth) + "], got " + std::to_string(settings.maxDepth));
    }
    if (settings.threads < 0) {
        complain("", "--threads", "must be >= 0 (0: all cores), got " + std::to_string(settings.threads));
    }
}

SceneDescription loadSceneText(const std::string& text, const std::string& sourceName,
                               const std::string& baseFolder, const LoadOptions& options) {
    return SceneReader(sourceName, baseFolder, options).read(text);
}

SceneDescription loadSceneFile(const std::string& path, const LoadOptions& options) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
        throw inputError(path, "", "no such file");
    }
    if (fs::is_directory(path, ec)) {
        throw inputError(path, "", "is a folder, not a scene file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw inputError(path, "", "cannot be read (permission denied?)");
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        throw inputError(path, "", "read error");
    }
    return loadSceneText(text.str(), path, fs::path(path).parent_path().string(), options);
}

}  // namespace tessera
