#include "tessera/bench/EmbreeBench.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/render/Tiles.hpp"

#include <embree3/rtcore.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

namespace tessera {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Owns an Embree device and the scene built on it from tessera's meshes (world-space triangles).
class EmbreeScene {
public:
    EmbreeScene(const Scene& scene, int threads, bool robust = false) {
        const std::string config = "threads=" + std::to_string(threads);
        device_ = rtcNewDevice(config.c_str());
        if (device_ == nullptr) {
            throw Error(ExitCode::failure, "Embree could not create a device");
        }
        scene_ = rtcNewScene(device_);
        if (robust) {
            rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
        }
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

    // rtcIntersect16 on up to 16 rays (lanes past `count` inactive); writes each ray's t (+inf on
    // a miss).
    void closestHit16(const Ray* rays, int count, float* t) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        alignas(64) RTCRayHit16 packet{};
        alignas(64) int valid[16];
        for (int i = 0; i < 16; ++i) {
            const Ray& ray = rays[i < count ? i : 0];
            valid[i] = i < count ? -1 : 0;
            packet.ray.org_x[i] = ray.origin.x;
            packet.ray.org_y[i] = ray.origin.y;
            packet.ray.org_z[i] = ray.origin.z;
            packet.ray.dir_x[i] = ray.direction.x;
            packet.ray.dir_y[i] = ray.direction.y;
            packet.ray.dir_z[i] = ray.direction.z;
            packet.ray.tnear[i] = 0.0f;
            packet.ray.tfar[i] = std::numeric_limits<float>::infinity();
            packet.ray.mask[i] = 0xFFFFFFFFu;
            packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene_, &context, &packet);
        for (int i = 0; i < count; ++i) {
            t[i] = packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity()
                                                                     : packet.ray.tfar[i];
        }
    }

    bool occluded(const Ray& ray, float tMax) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRay shadow{};
        shadow.org_x = ray.origin.x;
        shadow.org_y = ray.origin.y;
        shadow.org_z = ray.origin.z;
        shadow.dir_x = ray.direction.x;
        shadow.dir_y = ray.direction.y;
        shadow.dir_z = ray.direction.z;
        shadow.tnear = 0.0f;
        shadow.tfar = tMax;
        shadow.mask = 0xFFFFFFFFu;
        rtcOccluded1(scene_, &context, &shadow);
        return shadow.tfar < 0.0f;  // Embree sets tfar to -inf for an occluded ray
    }

    // rtcOccluded16 on the rays whose `active` flag is set among 16.
    void occluded16(const Ray* rays, const float* tMax, const bool* active, bool* blocked) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        alignas(64) RTCRay16 packet{};
        alignas(64) int valid[16];
        for (int i = 0; i < 16; ++i) {
            valid[i] = active[i] ? -1 : 0;
            packet.org_x[i] = rays[i].origin.x;
            packet.org_y[i] = rays[i].origin.y;
            packet.org_z[i] = rays[i].origin.z;
            packet.dir_x[i] = rays[i].direction.x;
            packet.dir_y[i] = rays[i].direction.y;
            packet.dir_z[i] = rays[i].direction.z;
            packet.tnear[i] = 0.0f;
            packet.tfar[i] = active[i] ? tMax[i] : 0.0f;
            packet.mask[i] = 0xFFFFFFFFu;
        }
        rtcOccluded16(valid, scene_, &context, &packet);
        for (int i = 0; i < 16; ++i) {
            blocked[i] = active[i] && packet.tfar[i] < 0.0f;
        }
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
    result.isa = isaName(bestIsa());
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
    EmbreeScene robust(scene, result.threads, true);
    robust.commit();

    const RenderSettings& settings = description.render;
    const Camera camera(description.camera, settings.width, settings.height);
    const auto pixels = static_cast<std::size_t>(settings.width) * static_cast<std::size_t>(settings.height);
    result.rays = pixels;
    const auto index = [&](int x, int y) {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(settings.width) + static_cast<std::size_t>(x);
    };
    std::vector<float> tesseraT(pixels);
    std::vector<float> embreeT(pixels);
    std::vector<float> packetT(pixels);
    std::vector<SurfaceHit> hits(pixels);
    constexpr float infinity = std::numeric_limits<float>::infinity();
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    const auto rate = [&](std::size_t rays, Clock::time_point start) {
        return static_cast<double>(rays) * 1e-6 / secondsSince(start);
    };
    // The camera rays, made once: every variant traces the same rays and none pays for making them.
    std::vector<Ray> cameraRays(pixels);
    for (int y = 0; y < settings.height; ++y) {
        for (int x = 0; x < settings.width; ++x) {
            cameraRays[index(x, y)] = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
        }
    }
    const auto pixelRay = [&](int x, int y) -> const Ray& { return cameraRays[index(x, y)]; };

    // The packets of a tile: squares of side x side pixels, row by row, clipped to the tile;
    // `trace(x0, y0, x1, y1)` traces one.
    const auto forEachPacket = [](const Tile& tile, int side, const auto& trace) {
        for (int y0 = tile.y0; y0 < tile.y1; y0 += side) {
            for (int x0 = tile.x0; x0 < tile.x1; x0 += side) {
                trace(x0, y0, std::min(x0 + side, tile.x1), std::min(y0 + side, tile.y1));
            }
        }
    };
    // The camera rays of pixels [x0, x1) x [y0, y1), row by row, into `packet`; slots[i] is lane i's pixel.
    const auto cameraPacket = [&](int x0, int y0, int x1, int y1, RayPacket& packet, std::size_t* slots) {
        for (int y = y0; y < y1; ++y) {
            for (int x = x0; x < x1; ++x) {
                slots[packet.size] = index(x, y);
                packet.add(pixelRay(x, y), infinity);
            }
        }
    };
    std::vector<float> tesseraPacketT(pixels);
    std::vector<float> foundT(pixels);  // the records' t, single or packet (Scene::closestHit)
    // tessera's camera packets of side x side pixels of `tile`, each answered by `query(packet,
    // store)`, which calls store(mask, results) with the lanes that hit and their records or
    // described hits (both carry t): out[pixel] is its lane's t, infinity where the lane missed.
    const auto tracePackets = [&](const Tile& tile, int side, std::vector<float>& out, const auto& query) {
        forEachPacket(tile, side, [&](int x0, int y0, int x1, int y1) {
            RayPacket packet;
            std::size_t slots[RayPacket::capacity];
            cameraPacket(x0, y0, x1, y1, packet, slots);
            query(packet, [&](RayPacket::Mask hit, const auto* results) {
                for (int i = 0; i < packet.size; ++i) {
                    out[slots[i]] = ((hit >> i) & 1u) != 0 ? results[i].t : infinity;
                }
            });
        });
    };
    std::size_t packetMismatches = 0;
    std::size_t recordMismatches = 0;
    const auto sameBits = [](float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; };

    // tessera's rays both ways: found and described (Scene::intersect, the SurfaceHit a renderer
    // shades), and found alone (Scene::closestHit, the record: what rtcIntersect1 returns).
    enum class Primary { tessera, embree1, embreeRobust, embree16, tessera16, tessera64, found, found16, found64 };
    const auto tracePrimary = [&](Primary kind) {
        const auto start = Clock::now();
        forEachTile(grid, result.threads, [&](const Tile& tile) {
            if (kind == Primary::found16 || kind == Primary::found64) {
                tracePackets(tile, kind == Primary::found16 ? 4 : 8, foundT, [&](const RayPacket& packet, auto&& store) {
                    HitRecord records[RayPacket::capacity];
                    store(scene.closestHits(packet, records), records);
                });
                return;
            }
            if (kind == Primary::tessera16 || kind == Primary::tessera64) {
                tracePackets(tile, kind == Primary::tessera16 ? 4 : 8, tesseraPacketT, [&](const RayPacket& packet, auto&& store) {
                    SurfaceHit packetHits[RayPacket::capacity];
                    store(scene.intersect(packet, packetHits), packetHits);
                });
                return;
            }
            if (kind == Primary::embree16) {
                forEachPacket(tile, 4, [&](int x0, int y0, int x1, int y1) {
                    Ray rays[16];
                    std::size_t slots[16];
                    int count = 0;
                    for (int y = y0; y < y1; ++y) {
                        for (int x = x0; x < x1; ++x) {
                            rays[count] = pixelRay(x, y);
                            slots[count++] = index(x, y);
                        }
                    }
                    float t[16];
                    embree.closestHit16(rays, count, t);
                    for (int i = 0; i < count; ++i) {
                        packetT[slots[i]] = t[i];
                    }
                });
                return;
            }
            // One loop a variant, so that no variant's rays pay for choosing among the others.
            const auto forEachPixel = [&](const auto& trace) {
                for (int y = tile.y0; y < tile.y1; ++y) {
                    for (int x = tile.x0; x < tile.x1; ++x) {
                        trace(pixelRay(x, y), index(x, y));
                    }
                }
            };
            switch (kind) {
            case Primary::embree1:
                forEachPixel([&](const Ray& ray, std::size_t i) { embreeT[i] = embree.closestHit(ray); });
                break;
            case Primary::embreeRobust:
                forEachPixel([&](const Ray& ray, std::size_t i) { embreeT[i] = robust.closestHit(ray); });
                break;
            case Primary::found:
                forEachPixel([&](const Ray& ray, std::size_t i) {
                    HitRecord record;
                    foundT[i] = scene.closestHit(ray, infinity, record) ? record.t : infinity;
                });
                break;
            default:
                forEachPixel([&](const Ray& ray, std::size_t i) {
                    tesseraT[i] = scene.intersect(ray, infinity, hits[i]) ? hits[i].t : infinity;
                });
                break;
            }
        });
        return rate(pixels, start);
    };

    // Shadow rays: from each hit of tessera's primary pass toward the first light, as `bench rays`.
    const bool haveLight = !scene.lights().empty();
    const glm::vec3 light = haveLight ? scene.lights().front().position : glm::vec3(0.0f);
    const auto shadowRay = [&](std::size_t i, float& length) {
        const glm::vec3 origin = offsetRayOrigin(hits[i].point, hits[i].geometricNormal, scene.scale());
        const glm::vec3 span = light - origin;
        length = glm::length(span);
        return Ray{origin, span / length};
    };
    std::vector<unsigned char> tesseraBlocked(pixels, 0);
    std::vector<unsigned char> embreeBlocked(pixels, 0);
    std::vector<unsigned char> packetBlocked(pixels, 0);
    std::vector<unsigned char> tesseraPacketBlocked(pixels, 0);
    enum class Shadow { tessera, embree1, embree16, tessera16, tessera64 };
    const auto traceShadow = [&](Shadow kind) {
        const auto start = Clock::now();
        forEachTile(grid, result.threads, [&](const Tile& tile) {
            if (kind == Shadow::tessera16 || kind == Shadow::tessera64) {
                forEachPacket(tile, kind == Shadow::tessera16 ? 4 : 8, [&](int x0, int y0, int x1, int y1) {
                    RayPacket packet;
                    std::size_t slots[RayPacket::capacity];
                    for (int y = y0; y < y1; ++y) {
                        for (int x = x0; x < x1; ++x) {
                            const std::size_t i = index(x, y);
                            if (std::isfinite(tesseraT[i])) {
                                float length = 0.0f;
                                const Ray ray = shadowRay(i, length);
                                slots[packet.size] = i;
                                packet.add(ray, length);
                            }
                        }
                    }
                    if (packet.size == 0) {
                        return;
                    }
                    const RayPacket::Mask blocked = scene.occluded(packet);
                    for (int i = 0; i < packet.size; ++i) {
                        tesseraPacketBlocked[slots[i]] = ((blocked >> i) & 1u) != 0 ? 1 : 0;
                    }
                });
                return;
            }
            if (kind == Shadow::embree16) {
                forEachPacket(tile, 4, [&](int x0, int y0, int x1, int y1) {
                    Ray rays[16];
                    float tMax[16] = {};
                    bool active[16] = {};
                    std::size_t slots[16] = {};
                    for (int k = 0; k < 16; ++k) {
                        const int x = x0 + k % 4;
                        const int y = y0 + k / 4;
                        if (x < x1 && y < y1 && std::isfinite(tesseraT[index(x, y)])) {
                            slots[k] = index(x, y);
                            rays[k] = shadowRay(slots[k], tMax[k]);
                            active[k] = true;
                        }
                    }
                    bool blocked[16];
                    embree.occluded16(rays, tMax, active, blocked);
                    for (int k = 0; k < 16; ++k) {
                        if (active[k]) {
                            packetBlocked[slots[k]] = blocked[k] ? 1 : 0;
                        }
                    }
                });
                return;
            }
            // One loop a variant, as for the primary rays.
            const auto forEachShadowRay = [&](const auto& trace) {
                for (int y = tile.y0; y < tile.y1; ++y) {
                    for (int x = tile.x0; x < tile.x1; ++x) {
                        const std::size_t i = index(x, y);
                        if (std::isfinite(tesseraT[i])) {
                            float length = 0.0f;
                            const Ray ray = shadowRay(i, length);
                            trace(ray, length, i);
                        }
                    }
                }
            };
            if (kind == Shadow::embree1) {
                forEachShadowRay([&](const Ray& ray, float length, std::size_t i) {
                    embreeBlocked[i] = embree.occluded(ray, length) ? 1 : 0;
                });
            } else {
                forEachShadowRay([&](const Ray& ray, float length, std::size_t i) {
                    tesseraBlocked[i] = scene.occluded(ray, length) ? 1 : 0;
                });
            }
        });
        return rate(result.shadowRays, start);
    };

    // One warm-up pass of each, then the measured repeats, the variants taking turns so that a drift
    // of the machine's speed touches them all alike.
    // tessera's packets and records are checked against its single rays' described hits after each
    // warm-up pass, to the bit.
    const Primary primaries[] = {Primary::tessera,   Primary::embree1, Primary::embreeRobust,
                                 Primary::embree16,  Primary::tessera16, Primary::tessera64,
                                 Primary::found,     Primary::found16, Primary::found64};
    const Shadow shadows[] = {Shadow::tessera, Shadow::embree1, Shadow::embree16, Shadow::tessera16, Shadow::tessera64};
    constexpr int primaryKinds = sizeof primaries / sizeof primaries[0];
    constexpr int shadowKinds = sizeof shadows / sizeof shadows[0];
    for (const Primary kind : primaries) {
        tracePrimary(kind);
        if (kind == Primary::tessera16 || kind == Primary::tessera64) {
            for (std::size_t i = 0; i < pixels; ++i) {
                packetMismatches += sameBits(tesseraPacketT[i], tesseraT[i]) ? 0 : 1;
            }
        }
        if (kind == Primary::found || kind == Primary::found16 || kind == Primary::found64) {
            for (std::size_t i = 0; i < pixels; ++i) {
                recordMismatches += sameBits(foundT[i], tesseraT[i]) ? 0 : 1;
            }
        }
    }
    // The shadow rays start at tessera's hits, so the primary pass above fixes them.
    for (std::size_t i = 0; i < pixels; ++i) {
        result.shadowRays += haveLight && std::isfinite(tesseraT[i]) ? 1 : 0;
    }
    if (haveLight) {
        for (const Shadow kind : shadows) {
            traceShadow(kind);
            if (kind == Shadow::tessera16 || kind == Shadow::tessera64) {
                for (std::size_t i = 0; i < pixels; ++i) {
                    packetMismatches +=
                        std::isfinite(tesseraT[i]) && tesseraPacketBlocked[i] != tesseraBlocked[i] ? 1 : 0;
                }
            }
        }
    }
    result.packetMismatches = packetMismatches;
    result.recordMismatches = recordMismatches;
    std::vector<double> primaryRates[primaryKinds];
    std::vector<double> shadowRates[shadowKinds];
    for (int r = 0; r < result.repeats; ++r) {
        for (int k = 0; k < primaryKinds; ++k) {
            primaryRates[k].push_back(tracePrimary(primaries[k]));
        }
        for (int k = 0; haveLight && k < shadowKinds; ++k) {
            shadowRates[k].push_back(traceShadow(shadows[k]));
        }
    }
    result.tesseraMraysPerSecond = Measurement::of(primaryRates[0]);
    result.embreeMraysPerSecond = Measurement::of(primaryRates[1]);
    result.embreeRobustMraysPerSecond = Measurement::of(primaryRates[2]);
    result.embreePacketMraysPerSecond = Measurement::of(primaryRates[3]);
    result.tesseraShadowMraysPerSecond = Measurement::of(shadowRates[0]);
    result.embreeShadowMraysPerSecond = Measurement::of(shadowRates[1]);
    result.embreeShadowPacketMraysPerSecond = Measurement::of(shadowRates[2]);
    result.tesseraPacket16MraysPerSecond = Measurement::of(primaryRates[4]);
    result.tesseraPacket64MraysPerSecond = Measurement::of(primaryRates[5]);
    result.foundMraysPerSecond = Measurement::of(primaryRates[6]);
    result.foundPacket16MraysPerSecond = Measurement::of(primaryRates[7]);
    result.foundPacket64MraysPerSecond = Measurement::of(primaryRates[8]);
    result.tesseraShadowPacket16MraysPerSecond = Measurement::of(shadowRates[3]);
    result.tesseraShadowPacket64MraysPerSecond = Measurement::of(shadowRates[4]);
    // embreeT holds the robust scene's last pass (it ran after the default one): the comparison is
    // with Embree's robust mode, the one that claims the same hits as a watertight test.
    const auto differ = [](float a, float b) {
        const bool aHit = std::isfinite(a);
        const bool bHit = std::isfinite(b);
        return aHit != bHit || (aHit && std::fabs(a - b) > 1e-4f * std::max(a, b));
    };
    for (std::size_t i = 0; i < pixels; ++i) {
        result.differingPixels += differ(tesseraT[i], embreeT[i]) || differ(tesseraT[i], packetT[i]) ? 1 : 0;
        result.differingShadows +=
            haveLight && std::isfinite(tesseraT[i]) &&
                    (tesseraBlocked[i] != embreeBlocked[i] || tesseraBlocked[i] != packetBlocked[i])
                ? 1
                : 0;
    }
    return result;
}

std::string EmbreeComparison::toText() const {
    const auto ratio = [](const Measurement& a, const Measurement& b) { return b.median > 0.0 ? a.median / b.median : 0.0; };
    char text[8192];
    std::snprintf(
        text, sizeof text,
        "scene     %s (%zu triangles, %zu primary rays, %zu shadow rays)\n"
        "machine   %s, %d threads; tessera ray kernel %s; Embree %s\n"
        "build     tessera %.1f ms (min %.1f, max %.1f), Embree %.1f ms (min %.1f, max %.1f)\n"
        "found     tessera's hits found, not described (Scene::closestHit: t, object, triangle, barycentrics, what "
        "rtcIntersect1 returns: the figure to compare with Embree's) %.2f Mrays/s (min %.2f, max %.2f), packets 4x4 %.2f "
        "(min %.2f, max %.2f), 8x8 %.2f (min %.2f, max %.2f)\n"
        "          found against robust rtcIntersect1 %.2f (rtcIntersect1 %.2f); packets against rtcIntersect16: 4x4 %.2f, "
        "8x8 %.2f; %zu rays whose record's t is not their described hit's to the bit\n"
        "primary   tessera found + described (Scene::intersect: the whole SurfaceHit) %.2f Mrays/s (min %.2f, max %.2f), "
        "packets 4x4 %.2f (min %.2f, max %.2f), 8x8 %.2f (min %.2f, max %.2f)\n"
        "          Embree rtcIntersect1 %.2f (min %.2f, max %.2f), robust %.2f (min %.2f, max %.2f), "
        "rtcIntersect16 4x4 %.2f (min %.2f, max %.2f)\n"
        "shadow    tessera %.2f Mrays/s (min %.2f, max %.2f), packets 4x4 %.2f (min %.2f, max %.2f), "
        "8x8 %.2f (min %.2f, max %.2f)\n"
        "          Embree rtcOccluded1 %.2f (min %.2f, max %.2f), rtcOccluded16 4x4 %.2f (min %.2f, max %.2f)\n"
        "ratio     tessera found + described runs at %.2f of Embree's speed (rtcIntersect1), %.2f (robust), %.2f (rtcIntersect16); "
        "shadows %.2f (rtcOccluded1), %.2f (rtcOccluded16)\n"
        "packets   tessera's packets found + described against rtcIntersect16: 4x4 %.2f, 8x8 %.2f; against rtcOccluded16: "
        "4x4 %.2f, 8x8 %.2f; %zu rays whose packet hit is not their single-ray hit to the bit\n"
        "hits      %zu pixels differ (hit against miss, or t apart by > 1e-4 relative, from robust rtcIntersect1 or "
        "rtcIntersect16); %zu shadow rays differ (blocked against not)\n"
        "median of %d repeats after one warm-up pass each, the variants taking turns\n",
        scene.c_str(), triangles, rays, shadowRays, cpu.c_str(), threads, isa.c_str(), embreeVersion.c_str(),
        tesseraBuildSeconds.median * 1e3, tesseraBuildSeconds.min * 1e3, tesseraBuildSeconds.max * 1e3,
        embreeBuildSeconds.median * 1e3, embreeBuildSeconds.min * 1e3, embreeBuildSeconds.max * 1e3,
        foundMraysPerSecond.median, foundMraysPerSecond.min, foundMraysPerSecond.max, foundPacket16MraysPerSecond.median,
        foundPacket16MraysPerSecond.min, foundPacket16MraysPerSecond.max, foundPacket64MraysPerSecond.median,
        foundPacket64MraysPerSecond.min, foundPacket64MraysPerSecond.max, ratio(foundMraysPerSecond, embreeRobustMraysPerSecond),
        ratio(foundMraysPerSecond, embreeMraysPerSecond), ratio(foundPacket16MraysPerSecond, embreePacketMraysPerSecond),
        ratio(foundPacket64MraysPerSecond, embreePacketMraysPerSecond), recordMismatches, tesseraMraysPerSecond.median, tesseraMraysPerSecond.min, tesseraMraysPerSecond.max,
        tesseraPacket16MraysPerSecond.median, tesseraPacket16MraysPerSecond.min, tesseraPacket16MraysPerSecond.max,
        tesseraPacket64MraysPerSecond.median, tesseraPacket64MraysPerSecond.min, tesseraPacket64MraysPerSecond.max,
        embreeMraysPerSecond.median, embreeMraysPerSecond.min, embreeMraysPerSecond.max,
        embreeRobustMraysPerSecond.median, embreeRobustMraysPerSecond.min, embreeRobustMraysPerSecond.max,
        embreePacketMraysPerSecond.median, embreePacketMraysPerSecond.min, embreePacketMraysPerSecond.max,
        tesseraShadowMraysPerSecond.median, tesseraShadowMraysPerSecond.min, tesseraShadowMraysPerSecond.max,
        tesseraShadowPacket16MraysPerSecond.median, tesseraShadowPacket16MraysPerSecond.min,
        tesseraShadowPacket16MraysPerSecond.max, tesseraShadowPacket64MraysPerSecond.median,
        tesseraShadowPacket64MraysPerSecond.min, tesseraShadowPacket64MraysPerSecond.max,
        embreeShadowMraysPerSecond.median, embreeShadowMraysPerSecond.min, embreeShadowMraysPerSecond.max,
        embreeShadowPacketMraysPerSecond.median, embreeShadowPacketMraysPerSecond.min,
        embreeShadowPacketMraysPerSecond.max, ratio(tesseraMraysPerSecond, embreeMraysPerSecond),
        ratio(tesseraMraysPerSecond, embreeRobustMraysPerSecond), ratio(tesseraMraysPerSecond, embreePacketMraysPerSecond),
        ratio(tesseraShadowMraysPerSecond, embreeShadowMraysPerSecond),
        ratio(tesseraShadowMraysPerSecond, embreeShadowPacketMraysPerSecond),
        ratio(tesseraPacket16MraysPerSecond, embreePacketMraysPerSecond),
        ratio(tesseraPacket64MraysPerSecond, embreePacketMraysPerSecond),
        ratio(tesseraShadowPacket16MraysPerSecond, embreeShadowPacketMraysPerSecond),
        ratio(tesseraShadowPacket64MraysPerSecond, embreeShadowPacketMraysPerSecond), packetMismatches,
        differingPixels, differingShadows,
        repeats);
    return text;
}

}  // namespace tessera
