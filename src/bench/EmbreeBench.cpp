#include "tessera/bench/EmbreeBench.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/render/Tiles.hpp"

#include <embree3/rtcore.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tessera {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Owns an Embree device and the scene built on it from tessera's meshes (world-space triangles).
class EmbreeScene {
public:
    EmbreeScene(const Scene& scene, int threads) {
        const std::string config = "threads=" + std::to_string(threads);
        device_ = rtcNewDevice(config.c_str());
        if (device_ == nullptr) {
            throw Error(ExitCode::failure, "Embree could not create a device");
        }
        scene_ = rtcNewScene(device_);
        for (const auto& object : scene.objects()) {
            const auto* soup = dynamic_cast<const TriangleSoup*>(object.get());
            RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
            const std::size_t count = soup->triangleCount();
            auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
                geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * count));
            auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
                geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), count));
            for (std::size_t i = 0; i < count; ++i) {
                const Triangle t = soup->triangle(i);
                for (int c = 0; c < 3; ++c) {
                    const glm::vec3 p = soup->transform().pointToWorld(t.p[c]);
                    const std::size_t v = 3 * i + static_cast<std::size_t>(c);
                    vertices[3 * v] = p.x;
                    vertices[3 * v + 1] = p.y;
                    vertices[3 * v + 2] = p.z;
                    indices[v] = static_cast<unsigned>(v);
                }
            }
            rtcCommitGeometry(geometry);
            rtcAttachGeometry(scene_, geometry);
            rtcReleaseGeometry(geometry);
        }
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;
    ~EmbreeScene() {
        rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
    }

    // Builds Embree's BVH (the default high-quality-off, static-scene settings); returns seconds.
    double commit() {
        const auto start = Clock::now();
        rtcCommitScene(scene_);
        return secondsSince(start);
    }

    float closestHit(const Ray& ray) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rayHit{};
        rayHit.ray.org_x = ray.origin.x;
        rayHit.ray.org_y = ray.origin.y;
        rayHit.ray.org_z = ray.origin.z;
        rayHit.ray.dir_x = ray.direction.x;
        rayHit.ray.dir_y = ray.direction.y;
        rayHit.ray.dir_z = ray.direction.z;
        rayHit.ray.tnear = 0.0f;
        rayHit.ray.tfar = std::numeric_limits<float>::infinity();
        rayHit.ray.mask = 0xFFFFFFFFu;
        rayHit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &context, &rayHit);
        return rayHit.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity() : rayHit.ray.tfar;
    }

private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
};

}  // namespace

bool embreeIsBuiltIn() {
    return true;
}

EmbreeComparison compareWithEmbree(const std::string& scenePath, int threads, int repeats, const LoadOptions& options) {
    EmbreeComparison result;
    result.scene = scenePath;
    result.cpu = cpuModel();
    result.threads = threads > 0 ? threads : omp_get_max_threads();
    result.repeats = std::max(1, repeats);
    result.embreeVersion = RTC_VERSION_STRING;

    result.tesseraBuildSeconds = measureSceneBuilds(scenePath, result.repeats, options);
    SceneDescription description = loadSceneFile(scenePath, options);
    const Scene& scene = description.scene;
    for (const auto& object : scene.objects()) {
        if (dynamic_cast<const TriangleSoup*>(object.get()) == nullptr) {
            throw inputError(scenePath, "", std::string("bench embree compares triangle meshes only, and this scene has a ") +
                                                object->typeName());
        }
    }
    result.triangles = scene.triangleCount();

    // One warm-up Embree build, then the measured repeats.
    std::vector<double> embreeBuilds;
    EmbreeScene(scene, result.threads).commit();
    for (int i = 0; i < result.repeats; ++i) {
        EmbreeScene rebuilt(scene, result.threads);
        embreeBuilds.push_back(rebuilt.commit());
    }
    result.embreeBuildSeconds = Measurement::of(embreeBuilds);
    EmbreeScene embree(scene, result.threads);
    embree.commit();

    const RenderSettings& settings = description.render;
    const Camera camera(description.camera, settings.width, settings.height);
    const auto pixels = static_cast<std::size_t>(settings.width) * static_cast<std::size_t>(settings.height);
    result.rays = pixels;
    std::vector<float> tesseraT(pixels);
    std::vector<float> embreeT(pixels);
    constexpr float infinity = std::numeric_limits<float>::infinity();
    const TileGrid grid(settings.width, settings.height, settings.tileSize);

    const auto trace = [&](bool withEmbree) {
        const auto start = Clock::now();
        forEachTile(grid, result.threads, [&](const Tile& tile) {
            for (int y = tile.y0; y < tile.y1; ++y) {
                for (int x = tile.x0; x < tile.x1; ++x) {
                    const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
                    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(settings.width) +
                                          static_cast<std::size_t>(x);
                    if (withEmbree) {
                        embreeT[i] = embree.closestHit(ray);
                    } else {
                        SurfaceHit hit;
                        tesseraT[i] = scene.intersect(ray, infinity, hit) ? hit.t : infinity;
                    }
                }
            }
        });
        return static_cast<double>(pixels) * 1e-6 / secondsSince(start);
    };
    trace(false);  // warm-up passes
    trace(true);
    std::vector<double> tesseraRates;
    std::vector<double> embreeRates;
    for (int r = 0; r < result.repeats; ++r) {
        tesseraRates.push_back(trace(false));
        embreeRates.push_back(trace(true));
    }
    result.tesseraMraysPerSecond = Measurement::of(tesseraRates);
    result.embreeMraysPerSecond = Measurement::of(embreeRates);
    for (std::size_t i = 0; i < pixels; ++i) {
        const bool tesseraHit = std::isfinite(tesseraT[i]);
        const bool embreeHit = std::isfinite(embreeT[i]);
        if (tesseraHit != embreeHit ||
            (tesseraHit && std::fabs(tesseraT[i] - embreeT[i]) > 1e-4f * std::max(tesseraT[i], embreeT[i]))) {
            ++result.differingPixels;
        }
    }
    return result;
}

std::string EmbreeComparison::toText() const {
    char text[2048];
    std::snprintf(text, sizeof text,
                  "scene     %s (%zu triangles, %zu primary rays)\n"
                  "machine   %s, %d threads; Embree %s\n"
                  "build     tessera %.1f ms (min %.1f, max %.1f), Embree %.1f ms (min %.1f, max %.1f)\n"
                  "primary   tessera %.2f Mrays/s (min %.2f, max %.2f), Embree %.2f Mrays/s (min %.2f, max %.2f)\n"
                  "ratio     tessera runs at %.2f of Embree's speed\n"
                  "hits      %zu pixels differ (hit against miss, or t apart by > 1e-4 relative)\n"
                  "median of %d repeats after one warm-up pass each\n",
                  scene.c_str(), triangles, rays, cpu.c_str(), threads, embreeVersion.c_str(),
                  tesseraBuildSeconds.median * 1e3, tesseraBuildSeconds.min * 1e3, tesseraBuildSeconds.max * 1e3,
                  embreeBuildSeconds.median * 1e3, embreeBuildSeconds.min * 1e3, embreeBuildSeconds.max * 1e3,
                  tesseraMraysPerSecond.median, tesseraMraysPerSecond.min, tesseraMraysPerSecond.max,
                  embreeMraysPerSecond.median, embreeMraysPerSecond.min, embreeMraysPerSecond.max,
                  embreeMraysPerSecond.median > 0.0 ? tesseraMraysPerSecond.median / embreeMraysPerSecond.median : 0.0,
                  differingPixels, repeats);
    return text;
}

}  // namespace tessera
