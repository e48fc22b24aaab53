#include "tessera/bench/Bench.hpp"

#include "tessera/core/Isa.hpp"

#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/render/Tiles.hpp"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>

namespace tessera {

Measurement Measurement::of(std::vector<double> samples) {
    if (samples.empty()) {
        return {};
    }
    std::sort(samples.begin(), samples.end());
    const std::size_t n = samples.size();
    const double median = n % 2 == 1 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
    return {median, samples.front(), samples.back()};
}

Measurement measureSceneBuilds(const std::string& scenePath, int repeats, const LoadOptions& options) {
    loadSceneFile(scenePath, options);
    std::vector<double> buildTimes;
    for (int i = 0; i < repeats; ++i) {
        buildTimes.push_back(loadSceneFile(scenePath, options).buildSeconds);
    }
    return Measurement::of(buildTimes);
}

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) == 0) {
            const std::size_t colon = line.find(':');
            if (colon != std::string::npos) {
                return line.substr(line.find_first_not_of(' ', colon + 1));
            }
        }
    }
    return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

struct PrimaryHit {
    glm::vec3 point;
    glm::vec3 normal;
    bool hit;
};

}  // namespace

RayBenchmark benchmarkRays(const std::string& scenePath, int threads, int repeats, const LoadOptions& options) {
    RayBenchmark result;
    result.scene = scenePath;
    result.cpu = cpuModel();
    result.threads = threads > 0 ? threads : omp_get_max_threads();
    result.repeats = std::max(1, repeats);

    result.buildSeconds = measureSceneBuilds(scenePath, result.repeats, options);
    SceneDescription description = loadSceneFile(scenePath, options);  // loaded last: the timed loads reuse memory

    const Scene& scene = description.scene;
    result.triangles = scene.triangleCount();
    std::set<const TriangleSoup::Parts*> counted;  // objects that share a soup's arrays hold them once
    for (const auto& object : scene.objects()) {
        const auto* soup = dynamic_cast<const TriangleSoup*>(object.get());
        if (soup != nullptr && counted.insert(&soup->parts()).second) {
            result.treeBytes += soup->memoryBytes();
        }
    }
    const RenderSettings& settings = description.render;
    result.width = settings.width;
    result.height = settings.height;
    const Camera camera(description.camera, settings.width, settings.height);
    const auto pixels = static_cast<std::size_t>(settings.width) * static_cast<std::size_t>(settings.height);
    std::vector<PrimaryHit> hits(pixels);
    const bool haveLight = !scene.lights().empty();
    const glm::vec3 lightPosition = haveLight ? scene.lights().front().position : glm::vec3(0.0f);
    constexpr float infinity = std::numeric_limits<float>::infinity();

    // Rays in the renderer's tile order: neighbours in a tile share most of their way through the tree.
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    const auto tracePrimary = [&] {
        forEachTile(grid, result.threads, [&](const Tile& tile) {
            for (int y = tile.y0; y < tile.y1; ++y) {
                for (int x = tile.x0; x < tile.x1; ++x) {
                    const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
                    SurfaceHit hit;
                    PrimaryHit& out = hits[static_cast<std::size_t>(y) * static_cast<std::size_t>(settings.width) +
                                           static_cast<std::size_t>(x)];
                    out.hit = scene.intersect(ray, infinity, hit);
                    out.point = hit.point;
                    out.normal = hit.geometricNormal;
                }
            }
        });
    };
    const auto traceShadow = [&] {
        std::size_t occluded = 0;
        forEachTile(grid, result.threads, [&](const Tile& tile) {
            std::size_t blockedInTile = 0;
            for (int y = tile.y0; y < tile.y1; ++y) {
                for (int x = tile.x0; x < tile.x1; ++x) {
                    const PrimaryHit& from = hits[static_cast<std::size_t>(y) * static_cast<std::size_t>(settings.width) +
                                                  static_cast<std::size_t>(x)];
                    if (!from.hit) {
                        continue;
                    }
                    const glm::vec3 origin = offsetRayOrigin(from.point, from.normal, scene.scale());
                    const glm::vec3 span = lightPosition - origin;
                    const float length = glm::length(span);
                    blockedInTile += scene.occluded({origin, span / length}, length) ? 1 : 0;
                }
            }
#pragma omp atomic
            occluded += blockedInTile;
        });
        result.shadowBlocked = occluded;
    };

    // One warm-up pass of each (caches, page faults, thread start-up), then the measured repeats.
    tracePrimary();
    result.primaryRays = pixels;
    result.primaryHits = static_cast<std::size_t>(std::count_if(hits.begin(), hits.end(), [](const PrimaryHit& h) { return h.hit; }));
    result.shadowRays = haveLight ? result.primaryHits : 0;
    if (haveLight) {
        traceShadow();
    }
    std::vector<double> primaryRates;
    std::vector<double> shadowRates;
    for (int r = 0; r < result.repeats; ++r) {
        auto start = Clock::now();
        tracePrimary();
        primaryRates.push_back(static_cast<double>(result.primaryRays) * 1e-6 /
                               std::chrono::duration<double>(Clock::now() - start).count());
        if (haveLight) {
            start = Clock::now();
            traceShadow();
            shadowRates.push_back(static_cast<double>(result.shadowRays) * 1e-6 /
                                  std::chrono::duration<double>(Clock::now() - start).count());
        }
    }
    result.primaryMraysPerSecond = Measurement::of(primaryRates);
    result.shadowMraysPerSecond = Measurement::of(shadowRates);
    return result;
}

std::string RayBenchmark::toText() const {
    char text[2048];
    const double bytesPerTriangle = triangles > 0 ? static_cast<double>(treeBytes) / static_cast<double>(triangles) : 0.0;
    std::snprintf(text, sizeof text,
                  "scene     %s (%zu triangles, %d x %d primary rays)\n"
                  "machine   %s, %d threads, ray kernel %s\n"
                  "build     %.1f ms (min %.1f, max %.1f) over %d loads after a warm-up load\n"
                  "memory    %.1f bytes per triangle (triangles, attributes and trees)\n"
                  "primary   %.2f Mrays/s (min %.2f, max %.2f), %zu of %zu rays hit\n"
                  "shadow    %.2f Mrays/s (min %.2f, max %.2f), %zu rays toward the first light, %zu blocked\n"
                  "median of %d repeats after one warm-up pass\n",
                  scene.c_str(), triangles, width, height, cpu.c_str(), threads, isaName(bestIsa()), buildSeconds.median * 1e3,
                  buildSeconds.min * 1e3, buildSeconds.max * 1e3, repeats, bytesPerTriangle,
                  primaryMraysPerSecond.median, primaryMraysPerSecond.min, primaryMraysPerSecond.max, primaryHits,
                  primaryRays, shadowMraysPerSecond.median, shadowMraysPerSecond.min, shadowMraysPerSecond.max,
                  shadowRays, shadowBlocked, repeats);
    return text;
}

std::string RayBenchmark::toJson() const {
    const auto measurement = [](const Measurement& m) {
        return nlohmann::json{{"median", m.median}, {"min", m.min}, {"max", m.max}};
    };
    const nlohmann::json json = {
        {"scene", scene},
        {"cpu", cpu},
        {"ray_kernel", isaName(bestIsa())},
        {"threads", threads},
        {"repeats", repeats},
        {"image", {{"width", width}, {"height", height}}},
        {"triangles", triangles},
        {"tree_bytes", treeBytes},
        {"build_s", measurement(buildSeconds)},
        {"primary_mrays_per_s", measurement(primaryMraysPerSecond)},
        {"shadow_mrays_per_s", measurement(shadowMraysPerSecond)},
        {"rays", {{"primary", primaryRays}, {"primary_hits", primaryHits}, {"shadow", shadowRays}, {"shadow_blocked", shadowBlocked}}},
    };
    return json.dump(2) + "\n";
}

}  // namespace tessera
