#include "tessera/app/RenderFlags.hpp"

#include <CLI/CLI.hpp>

#include <sched.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

namespace tessera {

namespace {

// "x,y,z" of --eye and --look-at: three finite numbers. A bad one is a usage error naming the flag.
glm::dvec3 parsePoint(const std::string& text, const std::string& flag) {
    glm::dvec3 point(0.0);
    std::istringstream in(text);
    std::string part;
    int count = 0;
    bool good = true;
    while (std::getline(in, part, ',')) {
        char* end = nullptr;
        const double value = std::strtod(part.c_str(), &end);
        good = good && count < 3 && end != part.c_str() && *end == '\0' && std::isfinite(value);
        if (good) {
            point[count] = value;
        }
        ++count;
    }
    if (!good || count != 3) {
        throw CLI::ValidationError(flag, "expected x,y,z (three finite numbers), got " + quotedText(text));
    }
    return point;
}

// The camera flags, into the options the scene is loaded with.
void addCameraOptions(CLI::App& command, CameraOverride& camera) {
    command.add_option_function<std::string>(
        "--eye", [&camera](const std::string& text) { camera.eye = parsePoint(text, "--eye"); },
        "Camera position x,y,z in world space; overrides the scene file (or a preview's automatic camera)");
    command.add_option_function<std::string>(
        "--look-at", [&camera](const std::string& text) { camera.lookAt = parsePoint(text, "--look-at"); },
        "Point x,y,z the camera looks at; overrides the scene file");
    command.add_option_function<float>(
        "--fov",
        [&camera](float degrees) {
            if (!(degrees > 0.0f && degrees < 180.0f)) {
                throw CLI::ValidationError("--fov", "must be in (0, 180) degrees, got " + std::to_string(degrees));
            }
            camera.fovDegrees = degrees;
        },
        "Vertical field of view in degrees, in (0, 180); overrides the scene file");
}

// The CPUs this process may run on (its affinity mask, as OpenMP counts them for "all cores").
int usableCpuCount() {
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    if (::sched_getaffinity(0, sizeof(cpus), &cpus) != 0) {
        return 1;
    }
    return CPU_COUNT(&cpus);
}

// The flag's text as a whole number within `range`, or the refusal: "" when it is one.
std::string refuseOutside(const IntegerRange& range, const std::string& text) {
    long long value = 0;
    const char* end = text.data() + text.size();
    const auto [stop, error] = std::from_chars(text.data(), end, value);
    if (error == std::errc::result_out_of_range) {
        return range.refusal(text);
    }
    if (error != std::errc() || stop != end) {
        return "expected an integer, got " + quotedText(text);
    }
    return range.contains(value) ? "" : range.refusal(text);
}

}  // namespace

CLI::Validator withinRange(const IntegerRange& range) {
    return CLI::Validator([range](std::string& text) { return refuseOutside(range, text); },
                          "in [" + std::to_string(range.low) + ", " + std::to_string(range.high) + "]");
}

CLI::Validator threadCountCheck() {
    const int cpus = usableCpuCount();
    const IntegerRange range{0, cpus};
    return CLI::Validator(
        [range, cpus](std::string& text) {
            const std::string refusal = refuseOutside(range, text);
            if (refusal.empty() || refusal.rfind("expected", 0) == 0) {
                return refusal;
            }
            return refusal + " (0: all cores; this process may run on " + std::to_string(cpus) +
                   " CPUs, and a render thread beyond them cannot make it faster)";
        },
        "in [0, " + std::to_string(cpus) + "]");
}

void RenderFlags::addTo(CLI::App& command) {
    command.add_option("--width", width, "Image width in pixels; overrides the scene file")->check(withinRange(imageSideRange));
    command.add_option("--height", height, "Image height in pixels; overrides the scene file")
        ->check(withinRange(imageSideRange));
    CLI::Option* uniform =
        command.add_option("--spp", spp, "Samples per pixel, a perfect square; overrides the scene file and turns its adaptive sampling off")
            ->check(withinRange(sppRange));
    // Adaptive supersampling (image.adaptive); the limits are validateRenderSettings', as for the scene file.
    const char* const turnsOn = "; overrides the scene file's image.adaptive and turns adaptive sampling on";
    command.add_flag("--adaptive", adaptive,
                     "Adaptive supersampling: min_spp samples per pixel, more where they disagree, up to max_spp")
        ->excludes(uniform);
    command.add_option("--min-spp", minSpp, std::string("Adaptive sampling's first round of samples per pixel, a power of 2 or a perfect square >= 2") + turnsOn)
        ->excludes(uniform);
    command.add_option("--max-spp", maxSpp, std::string("Adaptive sampling's most samples per pixel, min_spp times a power of 2") + turnsOn)
        ->excludes(uniform);
    command.add_option("--adaptive-threshold", adaptiveThreshold,
                       std::string("Standard deviation of a pixel's samples over their count to the power 1.5 and the "
                                   "square root of their mean rays per sample, s / (n^1.5 sqrt(c)) (image values in [0, 1]), "
                                   "above which it gets more samples") + turnsOn)
        ->excludes(uniform);
    command.add_option("--adaptive-contrast", adaptiveContrast,
                       std::string("Difference from a neighbour's first samples' mean (image values in [0, 1]) above which a "
                                   "pixel gets more samples once; 1 turns this test off") + turnsOn)
        ->excludes(uniform);
    command.add_option("--tile", tile, "Tile side in pixels; overrides the scene file")->check(withinRange(tileRange));
    command.add_option("-t,--threads", threads, "Render threads (0: all cores)")->check(threadCountCheck());
    command.add_option("--max-depth", maxDepth, "Reflection/refraction bounces; overrides the scene file")
        ->check(withinRange(maxDepthRange));
    command.add_option("--seed", seed, "Sampling seed; overrides the scene file")->check(withinRange(seedRange));
    command.add_flag("--no-jitter", noJitter, "Sample the centers of the grid cells");
    command.add_option("--light-samples", lightSamples,
                       "Points drawn on the area lights per shading point, a perfect square; overrides the scene file");
    // The names are render.texture_filter's (textureFilterName), so both accept the same words.
    std::map<std::string, TextureFilter> filters;
    for (const TextureFilter filter : allTextureFilters) {
        filters.emplace(textureFilterName(filter), filter);
    }
    command
        .add_option("--texture-filter", textureFilter,
                    "Image texture lookups: trilinear (mip-map levels for each ray cone's footprint, default) or "
                    "bilinear (full resolution); overrides the scene file")
        ->transform(CLI::CheckedTransformer(filters, CLI::ignore_case));
    addTreeOptions(command, load);
    addCameraOptions(command, load.camera);
    addMeshCacheOption(command, load);
    addEffectsOption(command, effects);
}

void RenderFlags::addSamplingTo(CLI::App& command) {
    const std::map<std::string, Sampling> names = {
        {"jittered", Sampling::jittered}, {"regular", Sampling::regular}, {"random", Sampling::random}};
    command
        .add_option("--sampling", sampling,
                    "Samples in a pixel: jittered (one per grid cell, default), regular (cell centers) or random "
                    "(uniform over the pixel); overrides the scene file")
        ->transform(CLI::CheckedTransformer(names, CLI::ignore_case))
        ->excludes("--no-jitter");
    command.get_option("--no-jitter")->description("Sample the centers of the grid cells (--sampling regular)");
}

LoadOptions RenderFlags::loadOptions() const {
    LoadOptions options = load;
    options.renderOverrides = [flags = *this](RenderSettings& settings) { flags.overrideSettings(settings); };
    return options;
}

void RenderFlags::applyTo(SceneDescription& description, const std::string& scenePath) const {
    overrideSettings(description.render);
    validateRenderSettings(description.render, SettingsOrigin::commandLine, scenePath);
}

void RenderFlags::overrideSettings(RenderSettings& settings) const {
    if (width) settings.width = *width;
    if (height) settings.height = *height;
    if (spp) {
        settings.spp = *spp;
        settings.adaptive.on = false;
    }
    if (adaptive || minSpp || maxSpp || adaptiveThreshold || adaptiveContrast) settings.adaptive.on = true;
    if (minSpp) settings.adaptive.minSpp = *minSpp;
    if (maxSpp) settings.adaptive.maxSpp = *maxSpp;
    if (adaptiveThreshold) settings.adaptive.threshold = *adaptiveThreshold;
    if (adaptiveContrast) settings.adaptive.contrast = *adaptiveContrast;
    if (tile) settings.tileSize = *tile;
    if (threads) settings.threads = *threads;
    if (maxDepth) settings.maxDepth = *maxDepth;
    if (seed) settings.seed = *seed;
    if (noJitter) settings.sampling = Sampling::regular;
    if (sampling) settings.sampling = *sampling;
    if (lightSamples) settings.lightSamples = *lightSamples;
    if (textureFilter) settings.textureFilter = *textureFilter;
}

void addTreeOptions(CLI::App& command, LoadOptions& load) {
    command.add_option("--leaf-size", load.maxLeafSize, "Most triangles per tree leaf; overrides the scene file")
        ->check(withinRange(leafSizeRange));
    const std::map<std::string, AABBoxTree::Builder> builders = {{"sah", AABBoxTree::Builder::sah},
                                                                 {"midpoint", AABBoxTree::Builder::midpoint}};
    command.add_option("--bvh", load.builder, "Tree builder: sah (default) or midpoint; overrides the scene file")
        ->transform(CLI::CheckedTransformer(builders, CLI::ignore_case));
    const std::map<std::string, TriangleTest> tests = {{"watertight", TriangleTest::watertight},
                                                       {"mt", TriangleTest::mollerTrumbore}};
    command.add_option("--intersector", load.triangleTest,
                       "Ray/triangle test: watertight (default) or mt (Moller-Trumbore); overrides the scene file")
        ->transform(CLI::CheckedTransformer(tests, CLI::ignore_case));
}

std::string userMeshCacheFolder() {
    const char* cacheHome = std::getenv("XDG_CACHE_HOME");
    if (cacheHome != nullptr && cacheHome[0] == '/') {
        return std::string(cacheHome) + "/tessera";
    }
    const char* home = std::getenv("HOME");
    if (home != nullptr && home[0] != '\0') {
        return std::string(home) + "/.cache/tessera";
    }
    return "";
}

void addMeshCacheOption(CLI::App& command, LoadOptions& load) {
    load.meshCacheFolder = userMeshCacheFolder();
    command.add_flag_callback(
        "--no-cache", [&load] { load.meshCacheFolder.clear(); },
        "Parse and build every OBJ mesh, neither reading nor writing the mesh cache ($XDG_CACHE_HOME/tessera)");
}

void addEffectsOption(CLI::App& command, std::string& list) {
    command.add_option("--effects", list,
                       "Effects to turn off (-name), force (+name) or all forced (all), comma-separated, "
                       "e.g. --effects=-shadows,-refraction; overrides the scene file's \"effects\"");
}

EffectRequests parseEffectList(const std::string& list) {
    EffectRequests requests;
    if (!list.empty()) {
        applyEffectList(list, "--effects", requests);
    }
    return requests;
}

}  // namespace tessera
