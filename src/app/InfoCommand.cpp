#include "tessera/app/InfoCommand.hpp"

#include "tessera/app/InterruptWatcher.hpp"
#include "tessera/app/RenderFlags.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>
#include <string>

namespace tessera {

namespace {

const char* vec3Text(const glm::dvec3& v, char* buffer, std::size_t size) {
    std::snprintf(buffer, size, "(%g, %g, %g)", v.x, v.y, v.z);
    return buffer;
}

// The `animation` line of `tessera info`, for an animated scene.
void printAnimationInfo(const Animation& animation) {
    if (!animation.animated()) {
        return;
    }
    const CameraTracks& camera = animation.camera;
    const bool cameraMoves = !camera.eye.empty() || !camera.lookAt.empty() || !camera.up.empty() || !camera.fovDegrees.empty();
    std::printf("animation  %d frames at %g fps; animates %s%zu object(s) and %zu light(s)\n", animation.frameCount,
                animation.fps, cameraMoves ? "the camera, " : "", animation.objects.size(), animation.lights.size());
}

}  // namespace

InfoCommand::InfoCommand(CLI::App& app) : Command(app, "info", "Describe a scene file without rendering it") {
    command().add_option("scene", scenePath_, "Scene file (JSON)")->required();
    addEffectsOption(command(), effects_);
    addVerboseFlag(command(), verbose_);
    addMeshCacheOption(command(), load_);
    load_.reservesImage = false;  // nothing is rendered
}

int InfoCommand::run() const {
    // A signal ends the command at once (nothing of it can be stopped midway), with exit code 130.
    const InterruptWatcher interrupts("nothing described");
    const EffectRequests commandLineEffects = parseEffectList(effects_);
    const SceneDescription description = loadSceneFile(scenePath_, load_);
    printWarnings(description, verbose_);
    const Scene& scene = description.scene;
    std::map<std::string, int> byType;
    for (const auto& object : scene.objects()) {
        ++byType[object->typeName()];
    }
    char a[96];
    char b[96];
    std::printf("scene      %s\n", scenePath_.c_str());
    std::printf("objects    %zu", scene.objects().size());
    const char* separator = " (";
    for (const auto& [type, count] : byType) {
        std::printf("%s%d %s", separator, count, type.c_str());
        separator = ", ";
    }
    std::printf("%s\n", byType.empty() ? "" : ")");
    std::printf("triangles  %zu\n", scene.triangleCount());
    std::string runnable;
    for (const Isa isa : supportedIsas()) {
        runnable += (runnable.empty() ? "" : ", ") + std::string(isaName(isa));
    }
    std::printf("kernel     %s ray kernel (chosen at start-up; this CPU runs %s; TESSERA_ISA forces one)\n",
                isaName(bestIsa()), runnable.c_str());
    std::printf("materials  %zu", scene.materials().size());
    separator = " (";
    for (const Material& material : scene.materials()) {
        std::printf("%s%s", separator, material.name.empty() ? "<default>" : material.name.c_str());
        separator = ", ";
    }
    std::printf("%s\n", scene.materials().empty() ? "" : ")");
    std::printf("lights     %zu\n", scene.lights().size());
    std::printf("textures   %zu image files decoded, %.1f MiB\n", description.textures.loaded,
                static_cast<double>(description.textures.memoryBytes) / (1024.0 * 1024.0));
    const AABB bounds = scene.boundedObjectsBounds();
    if (bounds.empty()) {
        std::printf("bounds     none (no bounded objects)\n");
    } else {
        const RenderSpace& space = description.renderSpace;
        std::printf("bounds     %s to %s\n", vec3Text(space.toWorld(bounds.min), a, sizeof a),
                    vec3Text(space.toWorld(bounds.max), b, sizeof b));
    }
    const RenderSettings& r = description.render;
    char samples[128];
    if (r.adaptive.on) {
        std::snprintf(samples, sizeof samples,
                      "adaptive %d to %d spp above s / (n^1.5 sqrt(c)) %g or neighbour contrast %g",
                      r.adaptive.minSpp, r.adaptive.maxSpp, static_cast<double>(r.adaptive.threshold),
                      static_cast<double>(r.adaptive.contrast));
    } else {
        std::snprintf(samples, sizeof samples, "%d spp", r.spp);
    }
    std::printf("image      %d x %d, %s (%s), tile %d, max depth %d, seed %llu\n", r.width, r.height, samples,
                samplingName(r.sampling), r.tileSize, r.maxDepth, static_cast<unsigned long long>(r.seed));
    const CameraSettings camera = description.worldCamera;
    std::printf("camera     eye %s, look_at %s, fov %g\n", vec3Text(camera.eye, a, sizeof a),
                vec3Text(camera.lookAt, b, sizeof b), static_cast<double>(camera.fovDegrees));
    std::printf("output     %s\n", description.outputPath.empty() ? "(none; -o or <scene>.png)" : description.outputPath.c_str());
    printAnimationInfo(description.animation);
    const EffectSet set = analyzeEffects(scene, r, combineRequests(description.effects, commandLineEffects));
    std::printf("effects    %s", set.describe("           ").c_str());
    return 0;
}

}  // namespace tessera
