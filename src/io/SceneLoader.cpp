#include "tessera/io/SceneLoader.hpp"

#include "tessera/core/Image.hpp"
#include "tessera/io/AnimationReader.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/MaterialReader.hpp"
#include "tessera/io/ModelPreview.hpp"
#include "tessera/io/ObjectReaders.hpp"
#include "tessera/io/Parameters.hpp"
#include "tessera/io/SceneFile.hpp"
#include "tessera/render/RenderMemory.hpp"
#include "tessera/scene/SceneBuilder.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace tessera {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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

// The offset of the token at which a SAX parse of `text` fails, and the token: nlohmann throws a
// number past double's range (out_of_range 406) without a position, so the text is walked again to
// find it. The walk keeps nothing; only its error is wanted.
struct ParseFailure {
    std::size_t offset = 0;
    std::string token;
};

class FailureFinder final : public nlohmann::json_sax<json> {
public:
    ParseFailure failure;

    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    // `position` is the byte after the token.
    bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception&) override {
        failure.token = token;
        failure.offset = position >= token.size() ? position - token.size() : 0;
        return false;
    }
};

// nlohmann's message without its prefix "[json.exception.parse_error.101] parse error at line L,
// column C: ", which the caller restates, and with the token it quotes ("last read: '...'") cut
// to a readable length: an unterminated 200 MB string is that token.
std::string parseErrorText(const std::string& what) {
    const std::size_t colon = what.find(": ");
    std::string text = colon == std::string::npos ? what : what.substr(colon + 2);
    const std::string lastRead = "last read: '";
    const std::size_t token = text.find(lastRead);
    if (token != std::string::npos && text.back() == '\'') {
        const std::size_t start = token + lastRead.size();
        text = text.substr(0, token) + "last read: " + quotedText(text.substr(start, text.size() - 1 - start));
    }
    return text;
}

json parseJson(const std::string& text, const std::string& source) {
    try {
        return json::parse(text);
    } catch (const json::parse_error& error) {
        // nlohmann reports the byte after the offending token.
        throw inputError(source, lineAndColumn(text, error.byte == 0 ? 0 : error.byte - 1),
                         "invalid JSON: " + parseErrorText(error.what()));
    } catch (const json::out_of_range&) {
        // The one out_of_range of parsing: a number that overflows double, such as 1e400.
        FailureFinder finder;
        json::sax_parse(text, &finder);
        throw inputError(source, lineAndColumn(text, finder.failure.offset),
                         "number " + quotedText(finder.failure.token) + " is not finite in double precision");
    }
}

// The file's camera, with the command line's overrides in place of what they give.
void readCamera(Parameters& camera, const CameraOverride& override, SceneDescription& scene) {
    camera.require("eye");
    camera.require("look_at");
    const glm::dvec3 fileEye = dvec3Value(*camera.value("eye"), camera.at("eye"), camera.source());
    scene.renderSpace.worldOrigin = override.eye.value_or(fileEye);
    CameraSettings& settings = scene.camera;
    settings.eye = glm::vec3(0.0f);
    settings.lookAt = camera.position("look_at", glm::dvec3(0.0), scene.renderSpace);
    settings.up = camera.vec3("up", settings.up);
    settings.fovDegrees = camera.number("fov", settings.fovDegrees, Range::open(0.0f, 180.0f));
    scene.worldCamera = settings;
    scene.worldCamera.lookAt = camera.position("look_at", glm::dvec3(0.0), RenderSpace{});
    if (override.lookAt) {
        settings.lookAt = scene.renderSpace.fromWorld(*override.lookAt);
        scene.worldCamera.lookAt = glm::vec3(*override.lookAt);
    }
    if (override.fovDegrees) {
        settings.fovDegrees = scene.worldCamera.fovDegrees = *override.fovDegrees;
    }
    scene.worldCamera.eye = glm::vec3(scene.renderSpace.worldOrigin);
    camera.finish();
    if (const CameraDefect defect = findCameraDefect(settings)) {
        if (override.any()) {
            throw usageError("--eye, --look-at, --fov: with the scene's camera, " + defect.key + " " + defect.problem);
        }
        camera.fail(camera.at(defect.key), defect.problem);
    }
}

// image.sampling ("jittered", "regular" or "random"), or the older image.jitter (false: regular).
void readSampling(Parameters& image, RenderSettings& render) {
    const bool hasSampling = image.has("sampling");
    if (image.has("jitter")) {
        if (hasSampling) {
            image.fail(image.at("jitter"), "conflicts with /image/sampling; give only \"sampling\"");
        }
        render.sampling = image.boolean("jitter", true) ? Sampling::jittered : Sampling::regular;
    }
    if (hasSampling) {
        const std::vector<std::string> names = {"jittered", "regular", "random"};
        render.sampling = *samplingFromName(names[image.choice("sampling", "sampling", names)]);
    }
}

// image.adaptive: on by being there. Its values are checked with the command line's by
// validateRenderSettings, so that both give the same limits and messages.
void readAdaptive(Parameters& adaptive, AdaptiveSampling& settings) {
    const long long anyInt = std::numeric_limits<int>::max();
    settings.on = true;
    settings.minSpp = static_cast<int>(adaptive.integer("min_spp", settings.minSpp, -anyInt, anyInt));
    settings.maxSpp = static_cast<int>(adaptive.integer("max_spp", settings.maxSpp, -anyInt, anyInt));
    settings.threshold = adaptive.number("threshold", settings.threshold);
    settings.contrast = adaptive.number("contrast", settings.contrast);
    adaptive.finish();
}

void readImage(Parameters& image, SceneFile& file) {
    RenderSettings& render = file.description.render;
    // The ranges are those of the flags (RenderSettings.hpp); sides over maxImageSide are left to
    // validateRenderSettings, whose message says how much memory the request would need.
    render.width = static_cast<int>(image.integer("width", render.width, imageSideRange));
    render.height = static_cast<int>(image.integer("height", render.height, imageSideRange));
    const bool hasSpp = image.has("spp");
    render.spp = static_cast<int>(image.integer("spp", render.spp, sppRange));
    if (image.has("adaptive")) {
        if (hasSpp) {
            image.fail(image.at("spp"), "conflicts with /image/adaptive, whose min_spp and max_spp set the samples; "
                                        "give only one");
        }
        Parameters adaptive = image.object("adaptive");
        readAdaptive(adaptive, render.adaptive);
    }
    render.tileSize = static_cast<int>(image.integer("tile", render.tileSize, tileRange));
    render.exposure = image.number("exposure", render.exposure, Range::closed(-64.0f, 64.0f));
    readSampling(image, render);
    if (image.has("output")) {
        file.description.outputPath = file.resolve(image.string("output"));
    }
    image.finish();
}

void readRender(Parameters& render, SceneDescription& scene) {
    RenderSettings& settings = scene.render;
    settings.maxDepth = static_cast<int>(render.integer("max_depth", settings.maxDepth, maxDepthRange));
    settings.ambient = render.color("ambient", settings.ambient);
    settings.background = render.color("background", settings.background);
    settings.seed = static_cast<std::uint64_t>(render.integer("seed", 0, seedRange));
    // Its limits are validateRenderSettings', shared with --light-samples.
    const long long anyInt = std::numeric_limits<int>::max();
    settings.lightSamples = static_cast<int>(render.integer("light_samples", settings.lightSamples, -anyInt, anyInt));
    scene.tree.maxLeafSize = static_cast<int>(render.integer("leaf_size", scene.tree.maxLeafSize, leafSizeRange));
    if (render.has("texture_filter")) {
        std::vector<std::string> names;
        for (const TextureFilter filter : allTextureFilters) {
            names.emplace_back(textureFilterName(filter));
        }
        settings.textureFilter = allTextureFilters[render.choice("texture_filter", "texture filter", names)];
    }
    if (render.has("bvh")) {
        scene.tree.builder = render.choice("bvh", "tree builder", {"sah", "midpoint"}) == 0 ? AABBoxTree::Builder::sah
                                                                                             : AABBoxTree::Builder::midpoint;
    }
    if (render.has("intersector")) {
        scene.triangleTest = render.choice("intersector", "ray/triangle test", {"watertight", "mt"}) == 0
                                 ? TriangleTest::watertight
                                 : TriangleTest::mollerTrumbore;
    }
    render.finish();
}

void readLights(const json& lights, SceneFile& file) {
    if (!lights.is_array()) {
        throw inputError(file.source, "/lights", "expected an array, got " + describeJson(lights));
    }
    SceneDescription& scene = file.description;
    for (std::size_t i = 0; i < lights.size(); ++i) {
        Parameters p = file.parameters(lights[i], "/lights/" + std::to_string(i));
        if (p.has("type")) {
            const std::string type = p.string("type");
            if (type != "point") {
                p.fail(p.at("type"), "unknown light type " + quotedText(type) + suggestion(type, {"point"}));
            }
        }
        PointLight light;
        p.require("position");
        light.position = p.position("position", glm::dvec3(0.0), scene.renderSpace);
        light.color = p.color("color", light.color);
        light.intensity = p.number("intensity", light.intensity, Range::nonNegative());
        p.finish();
        scene.scene.addLight(light);
    }
}

void readEffects(Parameters& effects, SceneDescription& scene) {
    for (const Effect effect : allEffects) {
        if (!effects.boolean(effectName(effect), true)) {
            const std::string problem = effectModeProblem(effect, EffectMode::off);
            if (!problem.empty()) {
                effects.fail(effects.at(effectName(effect)), problem);
            }
            scene.effects[static_cast<std::size_t>(effect)] = {EffectMode::off, "the scene file"};
        }
    }
    effects.finish();
}

// Sets the render's memory aside in the load's budget before any mesh is made: the image of the
// file's settings with the command line's overrides (docs/reliability.md, "Limits"). Settings that
// fail their checks reserve nothing: validateRenderSettings reports them once the file is read, in
// the order it always has. An image that alone passes the budget fails here, naming where its size
// was given.
void reserveImage(const RenderSettings& fileSettings, const LoadOptions& options, SceneFile& file) {
    RenderSettings settings = fileSettings;
    if (options.renderOverrides) {
        options.renderOverrides(settings);
    }
    try {
        validateRenderSettings(settings, SettingsOrigin::sceneFile, file.source);
    } catch (const Error&) {
        return;
    }
    const RenderMemory render(settings);
    MemoryBudget& budget = file.memory;
    budget.imageBytes = render.bytes();
    budget.imageName = render.name();
    if (budget.bytes > 0.0 && budget.imageBytes > budget.bytes) {
        const std::string what = "too large for memory: " + budget.imageName + " needs about " +
                                 humanBytes(budget.imageBytes) + "; " + budget.describeLimit();
        const bool fromFlags = settings.width != fileSettings.width || settings.height != fileSettings.height ||
                               settings.tileSize != fileSettings.tileSize || settings.adaptive.on != fileSettings.adaptive.on ||
                               settings.adaptive.maxSpp != fileSettings.adaptive.maxSpp;
        if (fromFlags) {
            throw usageError("--width/--height: " + what);
        }
        throw inputError(file.source, "/image", what);
    }
}

// Reads the whole file into `file`: every value checked, the objects recorded, nothing built.
void readSceneFile(const json& document, const LoadOptions& options, SceneFile& file) {
    Parameters root = file.parameters(document, "");
    // Which sections the file has, asked before any is read: an unknown top-level key (a misspelt
    // section) is reported as itself, not as what its absence leads to.
    const bool hasCamera = root.has("camera");
    const bool hasImage = root.has("image");
    const bool hasRender = root.has("render");
    const json* materials = root.value("materials");
    const json* lights = root.value("lights");
    const json* objects = root.value("objects");
    const bool hasEffects = root.has("effects");
    const bool hasAnimation = root.has("animation");
    root.finish();
    if (!hasCamera) {
        root.fail("/", "missing key 'camera'");
    }
    SceneDescription& scene = file.description;
    Parameters camera = root.object("camera");
    readCamera(camera, options.camera, scene);
    if (hasImage) {
        Parameters image = root.object("image");
        readImage(image, file);
    }
    if (hasRender) {
        Parameters render = root.object("render");
        readRender(render, scene);
    }
    if (options.maxLeafSize) {
        scene.tree.maxLeafSize = *options.maxLeafSize;
    }
    if (options.builder) {
        scene.tree.builder = *options.builder;
    }
    if (options.triangleTest) {
        scene.triangleTest = *options.triangleTest;
    }
    if (options.reservesImage) {
        reserveImage(scene.render, options, file);
    }
    if (materials != nullptr) {
        readMaterials(*materials, file);
    }
    if (lights != nullptr) {
        readLights(*lights, file);
    }
    if (objects != nullptr) {
        readObjects(*objects, animatedObjects(document, objects->is_array() ? objects->size() : 0), file);
    }
    if (hasEffects) {
        Parameters effects = root.object("effects");
        readEffects(effects, scene);
    }
    if (hasAnimation) {
        Parameters animation = root.object("animation");
        readAnimation(animation, objects, file);
    }
    validateRenderSettings(scene.render, SettingsOrigin::sceneFile, file.source);
}

// The files the scene was read from besides itself, for the outputs' checks: the meshes' OBJ files
// (the objects' "file"), the image textures and the MTL files that name them, each once (each is
// checked against every output; 100,000 objects may name one OBJ file).
void recordInputFiles(const json& document, SceneFile& file) {
    std::vector<std::string>& inputs = file.description.inputFiles;
    std::set<std::string> recorded;
    const auto add = [&](const std::string& path) {
        if (recorded.insert(path).second) {
            inputs.push_back(path);
        }
    };
    const json empty = json::array();
    for (const json& object : document.contains("objects") ? document.at("objects") : empty) {
        if (object.is_object() && object.contains("file") && object.at("file").is_string()) {
            add(file.resolve(object.at("file").get<std::string>()));
        }
    }
    for (const TextureRequest& request : file.textureRequests) {
        if (!request.path.empty()) {
            add(request.path);
        }
        if (request.source != file.source) {
            add(request.source);
        }
    }
}

}  // namespace

SceneDescription loadSceneText(const std::string& text, const std::string& sourceName,
                               const std::string& baseFolder, const LoadOptions& options) {
    SceneFile file;
    file.source = sourceName;
    file.folder = baseFolder;
    if (options.memoryLimitBytes) {
        file.memory.bytes = *options.memoryLimitBytes;
    }
    file.meshCache = MeshCache(options.meshCacheFolder);
    const json document = parseJson(text, sourceName);
    readSceneFile(document, options, file);
    SceneDescription& scene = file.description;
    scene.buildSeconds = buildScene(file.objects, scene.tree, scene.triangleTest, scene.scene);
    scene.warnings.insert(scene.warnings.end(), file.textureWarnings.begin(), file.textureWarnings.end());
    // The textures take what the load's budget has left after its meshes (docs/reliability.md, "Limits"),
    // with their mip-map pyramids only where the render looks them up trilinearly (the file's
    // texture filter with the command line's override): a bilinear render reads no level above 0.
    RenderSettings rendered = scene.render;
    if (options.renderOverrides) {
        options.renderOverrides(rendered);
    }
    const MipLevels levels = rendered.textureFilter == TextureFilter::trilinear ? MipLevels::all : MipLevels::imageOnly;
    scene.textures = loadRequestedTextures(file.textureRequests, scene.scene, scene.warnings, file.memory,
                                           file.recordedTriangles(), levels);
    recordInputFiles(document, file);
    return std::move(file.description);
}

SceneDescription loadSceneFile(const std::string& path, const LoadOptions& options) {
    if (isModelFile(path)) {
        return loadModelPreview(path, options);  // the model is among its inputs, as the mesh's file
    }
    SceneDescription description =
        loadSceneText(readInputFile(path, sceneFileInput), path, fs::path(path).parent_path().string(), options);
    description.inputFiles.insert(description.inputFiles.begin(), path);
    return description;
}

}  // namespace tessera
