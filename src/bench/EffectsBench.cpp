#include "tessera/bench/EffectsBench.hpp"

#include "tessera/core/Isa.hpp"

#include "tessera/render/Renderer.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace tessera {

namespace {

using Clock = std::chrono::steady_clock;

// The requests of an --effects list (none for "").
EffectRequests requestsOf(const std::string& list) {
    EffectRequests requests;
    if (!list.empty()) {
        applyEffectList(list, "--effects", requests);
    }
    return requests;
}

std::string joined(const std::vector<std::string>& words) {
    std::string text;
    for (const std::string& word : words) {
        text += (text.empty() ? "" : ", ") + word;
    }
    return text.empty() ? "none" : text;
}

}  // namespace

EffectsBenchmark benchmarkEffects(const std::string& scenePath, const EffectsBenchOptions& options) {
    const EffectRequests extra = requestsOf(options.effects);  // a bad list fails before the load
    const SceneDescription description = loadSceneFile(scenePath, options.load);
    RenderSettings settings = description.render;
    if (options.width) settings.width = *options.width;
    if (options.height) settings.height = *options.height;
    if (options.spp) settings.spp = *options.spp;
    settings.threads = options.threads;
    validateRenderSettings(settings, SettingsOrigin::commandLine, scenePath);
    const Scene& scene = description.scene;

    EffectsBenchmark result;
    result.scene = scenePath;
    result.cpu = cpuModel();
    result.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
    result.repeats = std::max(1, options.repeats);
    result.width = settings.width;
    result.height = settings.height;
    result.spp = settings.spp;
    result.maxDepth = settings.maxDepth;

    const auto variant = [&](const std::string& name, const EffectRequests& requests) {
        EffectsVariant v;
        v.name = name;
        v.effects = analyzeEffects(scene, settings, combineRequests(description.effects, requests));
        return v;
    };
    result.variants.push_back(variant("auto", {}));
    result.variants.push_back(variant("all", requestsOf("all")));
    for (const Effect effect : allEffects) {
        const std::string name = effectName(effect);
        if (!result.variants.front().effects.on(effect)) {
            result.offInAuto.push_back(name);
        } else if (!effectModeProblem(effect, EffectMode::off).empty()) {
            result.reportedOnly.push_back(name);
        } else {
            result.variants.push_back(variant("-" + name, requestsOf("-" + name)));
        }
    }
    if (!options.effects.empty()) {
        result.variants.push_back(variant(options.effects, extra));
    }

    // Warm-up: one render of each variant, `all` first so that every image can be compared with it.
    EffectsVariant& all = result.variants[1];
    const RenderResult general = Renderer(scene, description.camera, settings, all.effects).render();
    for (EffectsVariant& v : result.variants) {
        const RenderResult warmUp = &v == &all ? general : Renderer(scene, description.camera, settings, v.effects).render();
        v.rays = warmUp.rays;
        v.pixelsDifferingFromAll = countDifferentPixels(warmUp.image, general.image);
    }
    std::vector<std::vector<double>> seconds(result.variants.size());
    for (int repeat = 0; repeat < result.repeats; ++repeat) {
        for (std::size_t i = 0; i < result.variants.size(); ++i) {
            const Renderer renderer(scene, description.camera, settings, result.variants[i].effects);
            const auto start = Clock::now();
            renderer.render();
            seconds[i].push_back(std::chrono::duration<double>(Clock::now() - start).count());
        }
    }
    for (std::size_t i = 0; i < result.variants.size(); ++i) {
        result.variants[i].renderSeconds = Measurement::of(seconds[i]);
    }
    return result;
}

std::string EffectsBenchmark::toText() const {
    std::string text;
    char line[512];
    std::snprintf(line, sizeof line, "scene        %s: %d x %d, %d spp, max depth %d\n", scene.c_str(), width,
                  height, spp, maxDepth);
    text += line;
    std::snprintf(line, sizeof line, "machine      %s, %d threads, ray kernel %s\n", cpu.c_str(), threads, isaName(bestIsa()));
    text += line;
    std::snprintf(line, sizeof line,
                  "renders      median (min-max) of %d, after one warm-up render of each variant, interleaved\n",
                  repeats);
    text += line;
    std::snprintf(line, sizeof line, "%-24s %-24s %7s %10s %10s %10s %10s %11s %10s\n", "variant", "render s",
                  "vs all", "primary", "shadow", "reflection", "refraction", "total", "px != all");
    text += line;
    const double allSeconds = variants.size() > 1 ? variants[1].renderSeconds.median : 0.0;
    for (const EffectsVariant& v : variants) {
        char time[64];
        std::snprintf(time, sizeof time, "%.3f (%.3f-%.3f)", v.renderSeconds.median, v.renderSeconds.min,
                      v.renderSeconds.max);
        const double speedup = v.renderSeconds.median > 0.0 ? allSeconds / v.renderSeconds.median : 0.0;
        std::snprintf(line, sizeof line, "%-24s %-24s %6.2fx %10llu %10llu %10llu %10llu %11llu %10zu\n",
                      v.name.c_str(), time, speedup, static_cast<unsigned long long>(v.rays.primary),
                      static_cast<unsigned long long>(v.rays.shadow),
                      static_cast<unsigned long long>(v.rays.reflection),
                      static_cast<unsigned long long>(v.rays.refraction),
                      static_cast<unsigned long long>(v.rays.total()), v.pixelsDifferingFromAll);
        text += line;
    }
    text += "off in auto  " + joined(offInAuto) + "\n";
    text += "not timed    " + joined(reportedOnly) + (reportedOnly.empty() ? "" : " (reported only)") + "\n";
    return text;
}

}  // namespace tessera
