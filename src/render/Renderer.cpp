#include "tessera/render/Renderer.hpp"

#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/TangentFrame.hpp"
#include "tessera/render/Tiles.hpp"

#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

namespace tessera {

namespace {

constexpr float infinity = std::numeric_limits<float>::infinity();

// The mask of a packet's lanes [0, count), count <= RayPacket::capacity.
RayPacket::Mask firstLanes(int count) {
    return count == RayPacket::capacity ? ~RayPacket::Mask{0} : (RayPacket::Mask{1} << count) - 1;
}

// The side n of an n x n grid of `count` samples (a perfect square).
int gridSide(int count) {
    return static_cast<int>(std::lround(std::sqrt(static_cast<double>(count))));
}

bool cancelRequested(const CancelFlag* cancel) {
    return cancel != nullptr && cancel->requested();
}

// What the pixels of some tiles cost: their rays and their samples.
struct TileWork {
    RayCounters rays;
    SampleTally samples;

    TileWork& operator+=(const TileWork& other) {
        rays += other.rays;
        samples += other.samples;
        return *this;
    }
};

// Runs `renderBlock(block, work, scratch)` for the pixels of tiles [firstTile, firstTile + tileCount),
// tile by tile, in blocks of at most blockSide x blockSide pixels (rows of blocks from the tile's top
// left, cut short at its edges), and sums the per-tile counters and samples that renderBlock adds to
// `work`. `scratch` is the Scratch of the thread that renders the block, made once per thread for
// the whole call: nothing is allocated per block. Once `cancel` is requested, each thread stops at
// its next block and skips the tiles left (an OpenMP loop cannot be left early, but its remaining
// iterations then cost nothing); inside a block, PixelSampler looks at `cancel` between rows of
// samples.
template <class Scratch, class RenderBlock>
TileWork forEachBlockInTiles(const RenderSettings& settings, RenderProgress* progress, const CancelFlag* cancel,
                             int firstTile, int tileCount, int blockSide, RenderBlock&& renderBlock) {
    TileWork total;
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    // forEachTile's team has settings.threads threads, or OpenMP's default where that is 0.
    std::vector<Scratch> scratches(static_cast<std::size_t>(std::max(settings.threads, omp_get_max_threads())));
    forEachTile(grid, firstTile, tileCount, settings.threads, [&](const Tile& tile) {
        TileWork work;
        Scratch& scratch = scratches[static_cast<std::size_t>(omp_get_thread_num())];
        for (int y = tile.y0; y < tile.y1; y += blockSide) {
            for (int x = tile.x0; x < tile.x1; x += blockSide) {
                if (cancelRequested(cancel)) {
                    return;
                }
                renderBlock(Tile{x, y, std::min(x + blockSide, tile.x1), std::min(y + blockSide, tile.y1)}, work, scratch);
            }
        }
#pragma omp critical(tessera_ray_counters)
        total += work;
        if (progress != nullptr) {
            progress->tileFinished(work.rays.total());
        }
    });
    return total;
}

// Adaptive sampling's two kinds of work in one parallel loop: `traceFirst(tile, work, scratch)` for
// the tiles [firstHolder, firstHolder + holders) that hold first rounds, then `refine(tile, work,
// scratch)` for tiles [first, first + count), which reads the first rounds of the holder tiles
// around it. The items are handed out one at a time, in that order, from one counter, so that
// every first-round tile is taken (and is being traced, waiting on nothing) before any refinement
// tile; a refinement tile then waits only for the first rounds of the holder tiles beside it, not
// for all of them (a second loop would wait at its start for the slowest thread of the first).
// Sums the work and reports the refined tiles to `progress` as forEachBlockInTiles does; once
// `cancel` is requested each item is skipped, its first rounds counted as done.
template <class Scratch, class TraceFirst, class Refine>
TileWork forFirstRoundsThenRefinement(const RenderSettings& settings, RenderProgress* progress, const CancelFlag* cancel,
                                      int firstHolder, int holders, int first, int count, TraceFirst&& traceFirst,
                                      Refine&& refine) {
    TileWork total;
    const TileGrid grid(settings.width, settings.height, settings.tileSize);
    const int threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();
    std::vector<Scratch> scratches(static_cast<std::size_t>(threads));
    const std::unique_ptr<std::atomic<bool>[]> traced(new std::atomic<bool>[static_cast<std::size_t>(std::max(1, holders))]());
    std::atomic<int> next{0};
#pragma omp parallel num_threads(threads)
    {
        Scratch& scratch = scratches[static_cast<std::size_t>(omp_get_thread_num())];
        TileWork threadWork;
        for (int item = next.fetch_add(1); item < holders + count; item = next.fetch_add(1)) {
            TileWork work;
            if (item < holders) {
                if (!cancelRequested(cancel)) {
                    traceFirst(grid.tile(firstHolder + item), work, scratch);
                }
                traced[static_cast<std::size_t>(item)].store(true, std::memory_order_release);
                threadWork += work;
                continue;
            }
            const int index = first + item - holders;
            const int row = index / grid.tilesX;
            const int column = index % grid.tilesX;
            for (int r = std::max(0, row - 1); r <= std::min(grid.tilesY - 1, row + 1); ++r) {
                for (int c = std::max(0, column - 1); c <= std::min(grid.tilesX - 1, column + 1); ++c) {
                    const int holder = r * grid.tilesX + c - firstHolder;
                    while (holder >= 0 && holder < holders && !traced[static_cast<std::size_t>(holder)].load(std::memory_order_acquire)) {
                        std::this_thread::yield();
                    }
                }
            }
            if (cancelRequested(cancel)) {
                continue;
            }
            refine(grid.tile(index), work, scratch);
            threadWork += work;
            if (progress != nullptr) {
                progress->tileFinished(work.rays.total());
            }
        }
#pragma omp critical(tessera_ray_counters)
        total += threadWork;
    }
    return total;
}

// The same one pixel at a time: `renderPixel(x, y, counters)` returns the samples the pixel took.
template <class RenderPixel>
TileWork forEachPixelInTiles(const RenderSettings& settings, RenderProgress* progress, const CancelFlag* cancel,
                             int firstTile, int tileCount, RenderPixel&& renderPixel) {
    struct NoScratch {};
    return forEachBlockInTiles<NoScratch>(settings, progress, cancel, firstTile, tileCount, 1, [&](const Tile& pixel, TileWork& work, NoScratch&) {
        work.samples.addPixel(renderPixel(pixel.x0, pixel.y0, work.rays));
    });
}

// The camera rays of a block of 8 x 8 pixels, one sample index at a time, are traced as one packet:
// docs/performance.md ("Packets") measured packets of 8 x 8 faster than of 4 x 4 on every scene.
constexpr int packetSide = 8;
static_assert(packetSide * packetSide <= RayPacket::capacity && packetSide * packetSide <= PixelSampler::maxBlockPixels,
              "a block's rays of one sample index fill one packet");
static_assert(PixelSampler::maxBlockPixels <= RayPacket::capacity, "an adaptive batch of camera rays fits one packet");

// Adaptive sampling traces a batch of at most this many camera rays one by one, not as a packet:
// the mesh walk takes a packet of so few rays one ray at a time anyway (geometry/WideKernel.inl's
// singleRayThreshold, measured there), and single rays skip the packet's set-up. A batch is that
// small only at the end of a band's round (PixelSampler::estimateTile fills them to 64).
constexpr int mostSingleCameraRays = 2;

// A packet of at most this many reflection, refraction or shadow rays below the camera rays' level
// is traced one ray at a time: the scene's and the objects' packet forms pay a set-up per packet
// (copies of its 64 lanes, hit arrays) that few rays do not earn back. Measured on Cornell-Water
// against 0, 8, 16 and 64 (docs/performance.md, "Secondary rays in packets").
constexpr int mostSingleSecondaryRays = 32;

// The slots of Renderer::SecondaryRay's, in the order of their terms in a hit's color.
constexpr int mirrorSlot = 0;
constexpr int fresnelReflectionSlot = 1;
constexpr int refractionSlot = 2;

// The effects a shading path traces, as compile-time constants: a path without an effect holds no
// code for it, so that no ray pays a branch for work the render does not need.
template <bool Shadows, bool Reflection, bool Refraction, bool Texture, bool AreaLights>
struct ShadingPath {
    static constexpr bool shadows = Shadows;
    static constexpr bool reflection = Reflection;
    static constexpr bool refraction = Refraction;
    static constexpr bool texture = Texture;
    static constexpr bool areaLights = AreaLights;
};

constexpr std::size_t shadingPathFlags = 5;

// Calls visit(ShadingPath<on[0], ..., on[4]>{}), choosing among the 32 instantiations by one flag
// at a time (the flags already chosen are `Chosen`).
template <bool... Chosen, class Visit>
decltype(auto) withShadingPath(const std::array<bool, shadingPathFlags>& on, Visit&& visit) {
    if constexpr (sizeof...(Chosen) == shadingPathFlags) {
        return visit(ShadingPath<Chosen...>{});
    } else {
        return on[sizeof...(Chosen)] ? withShadingPath<Chosen..., true>(on, std::forward<Visit>(visit))
                                     : withShadingPath<Chosen..., false>(on, std::forward<Visit>(visit));
    }
}

MapSwitches mapSwitchesOf(const EffectSet& effects) {
    MapSwitches maps;
    for (const TextureMapKind& kind : textureMapKinds()) {
        maps.applied[static_cast<std::size_t>(kind.slot)] = effects.on(mapEffect(kind.slot));
    }
    return maps;
}

// Renderer::looksUpMaps_: for each of the scene's materials, whether it has a map of a kind that
// `maps` applies, the opacity map aside.
std::vector<std::uint8_t> materialsLookingUpMaps(const Scene& scene, const MapSwitches& maps) {
    std::vector<std::uint8_t> looksUp;
    looksUp.reserve(scene.materials().size());
    for (const Material& material : scene.materials()) {
        bool any = false;
        for (const TextureMapKind& kind : textureMapKinds()) {
            any = any || (kind.slot != MapSlot::opacity && maps[kind.slot] && material.*kind.map);
        }
        looksUp.push_back(any ? 1 : 0);
    }
    return looksUp;
}

// The path's `texture` flag stands for every texture lookup: the diffuse texture and the other maps.
std::array<bool, shadingPathFlags> shadingPathOf(const EffectSet& effects) {
    return {effects.on(Effect::shadows), effects.on(Effect::reflection), effects.on(Effect::refraction),
            mapSwitchesOf(effects).any(), effects.on(Effect::areaLights)};
}

// The generator of the light samples at one shading point, seeded from the scene's seed and the
// ray that reached the point (its origin and direction, bit for bit). The ray is a function of
// its pixel alone (the pixel's own generator places the camera ray; each bounce follows from the
// hit), so the samples, like the image, do not depend on threads or tiles.
Random lightSampleGenerator(std::uint64_t sceneSeed, const Ray& ray) {
    // FNV-1a over the six coordinates' bits; Random::forPixel then mixes the 64 bits (SplitMix64).
    std::uint64_t key = 0xcbf29ce484222325ULL;
    for (const float coordinate : {ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y,
                                   ray.direction.z}) {
        std::uint32_t bits = 0;
        std::memcpy(&bits, &coordinate, sizeof bits);
        key = (key ^ bits) * 0x100000001b3ULL;
    }
    return Random::forPixel(sceneSeed, static_cast<int>(static_cast<std::uint32_t>(key)),
                            static_cast<int>(static_cast<std::uint32_t>(key >> 32)));
}

// The shadow ray from `origin` to a point light at `target`, and its length.
struct ShadowRay {
    Ray ray;
    float length;
};

ShadowRay shadowRayTo(const glm::vec3& origin, const glm::vec3& target) {
    const glm::vec3 span = target - origin;
    const float length = glm::length(span);
    return {{origin, span / length}, length};
}

// A Lambertian surface of albedo a under irradiance E has radiance a E / pi; the point lights'
// irradiance (color * intensity / d^2) already stands for E / pi, so area light is brought to the
// same units: a white surface facing an emitter that fills its sky has the emitter's radiance.
constexpr float inversePi = 0.318309886183790671538f;

// The outward shading normal tilted toward the tangent-space normal `local` of a normal map
// (x along dp/du, y along dp/dv, z along the normal). A map value of exactly (0, 0, 1) leaves the
// normal as it is, bit for bit.
glm::vec3 applyNormalMap(const glm::vec3& outward, const SurfaceHit& hit, const glm::vec3& local) {
    if (local.x == 0.0f && local.y == 0.0f && local.z > 0.0f) {
        return outward;
    }
    const glm::vec3 tilted = tangentFrame(outward, hit.dpdu, hit.dpdv).toWorld(local);
    const float length = glm::length(tilted);
    return length > 0.0f && std::isfinite(length) ? tilted / length : outward;
}

// Blinn 1978, "Simulation of Wrinkled Surfaces": the surface moved by h along its normal has, to
// first order, the normal n - grad h, with grad h the height's slope along the tangent frame
// (dh/du / |dp/du| along the tangent, likewise v). The slopes are forward differences over one
// texel of the map (its featureSize), as in pbrt-v4's BumpMap.
// Filtered over a footprint `uvWidth` across, the differences span a texel of the level looked up.
glm::vec3 applyBumpMap(const glm::vec3& outward, const SurfaceHit& hit, const Texture& height, float scale,
                       float uvWidth, RayCounters& rays) {
    const TangentFrame frame = tangentFrame(outward, hit.dpdu, hit.dpdv);
    const glm::vec2 step = height.filteredFeatureSize(uvWidth);
    const float here = height.filtered(hit.uv, uvWidth).x;
    const float alongU = height.filtered(hit.uv + glm::vec2(step.x, 0.0f), uvWidth).x;
    const float alongV = height.filtered(hit.uv + glm::vec2(0.0f, step.y), uvWidth).x;
    rays.textureLookups += 3;
    const float slopeU = scale * (alongU - here) / (step.x * frame.unitsPerU);
    const float slopeV = scale * (alongV - here) / (step.y * frame.unitsPerV);
    if (slopeU == 0.0f && slopeV == 0.0f) {
        return outward;  // flat here: the normal as it was, bit for bit
    }
    const glm::vec3 bumped = outward - slopeU * frame.tangent - slopeV * frame.bitangent;
    const float length = glm::length(bumped);
    return length > 0.0f && std::isfinite(length) ? bumped / length : outward;
}

}  // namespace

Renderer::Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings)
    : Renderer(scene, camera, settings, analyzeEffects(scene, settings)) {}

Renderer::Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings, EffectSet effects)
    : scene_(scene),
      settings_(settings),
      camera_(camera, settings.width, settings.height),
      effects_(std::move(effects)),
      sampler_(settings, effects_.on(Effect::antiAliasing)),
      lightSamplesPerSide_(gridSide(settings.lightSamples)),
      maps_(mapSwitchesOf(effects_)),
      looksUpMaps_(materialsLookingUpMaps(scene, maps_)),
      sampleCone_(cameraRayCone(camera, settings.height, gridSide(sampler_.fewestSamples()))),
      adaptiveCone_(cameraRayCone(camera, settings.height, gridSide(sampler_.mostSamples()))),
      filterTextures_(effects_.on(Effect::textureFiltering)) {}

int Renderer::tileCount() const {
    return TileGrid(settings_.width, settings_.height, settings_.tileSize).count();
}

RenderResult Renderer::render(RenderProgress* progress, const CancelFlag* cancel) const {
    RenderResult result;
    result.image = Image::unfilled(settings_.width, settings_.height);  // every tile writes its pixels
    renderTiles(0, tileCount(), result, progress, cancel);
    result.cancelled = cancelRequested(cancel);
    return result;
}

void Renderer::renderTiles(int firstTile, int count, RenderResult& result, RenderProgress* progress,
                           const CancelFlag* cancel) const {
    withShadingPath(shadingPathOf(effects_), [&](auto path) {
        renderPath<decltype(path)>(firstTile, count, PixelValue::radiance, result, progress, cancel);
    });
}

template <class Path>
void Renderer::renderPath(int firstTile, int tileCount, PixelValue value, RenderResult& result, RenderProgress* progress,
                          const CancelFlag* cancel) const {
    const float exposureScale = std::exp2(settings_.exposure);
    std::atomic<std::uint64_t> caughtNonFinite{0};  // pixels; rare, so the shared counter costs nothing
    const auto store = [&](int x, int y, const PixelEstimate& pixel) {
        if (pixel.caughtNonFinite) {
            caughtNonFinite.fetch_add(1, std::memory_order_relaxed);
        }
        result.image.at(x, y) = value == PixelValue::radiance ? pixel.mean * exposureScale
                                                              : glm::vec3(static_cast<float>(pixel.samples));
    };

    TileWork work;
    if (sampler_.adaptive()) {
        // A pixel's first round is compared with its neighbours' (Mitchell's test), so adaptive
        // sampling traces the first rounds of whole rows of tiles (and of the pixel rows above and
        // below them) first, tile by tile, and then refines each tile reading its neighbours'
        // first rounds (forFirstRoundsThenRefinement): a first round is traced once, not again by
        // each tile beside it. Its
        // batches of camera rays are traced as packets, those of too few rays for a packet to pay
        // one by one. Each sample's rays go to the sampler's stopping rule (its cost): a single
        // ray's are what it adds to the counters, less its continuations past cut-outs, as a
        // packet's lanes count them (PacketLevel::laneRays).
        const auto traceBatch = [&](TileWork& tileWork, PacketWork& packets) {
            return [&](const glm::vec2* positions, int count, int, glm::vec3* samples, std::uint32_t* sampleRays) {
                if (count > mostSingleCameraRays) {
                    tracePrimaryPacket<Path>(positions, count, adaptiveCone_, packets, samples, tileWork.rays, sampleRays);
                    return;
                }
                tileWork.rays.primary += static_cast<std::uint64_t>(count);
                for (int k = 0; k < count; ++k) {
                    const std::uint64_t before = tileWork.rays.total() - tileWork.rays.cutout;
                    samples[k] = trace<Path>(camera_.generateRay(positions[k].x, positions[k].y), adaptiveCone_, 0, tileWork.rays);
                    sampleRays[k] = static_cast<std::uint32_t>(1 + tileWork.rays.total() - tileWork.rays.cutout - before);
                }
            };
        };
        const TileGrid grid(settings_.width, settings_.height, settings_.tileSize);
        const int end = firstTile + tileCount;
        const int rowsAtOnce = PixelSampler::firstRoundTileRows(settings_.width, settings_.tileSize);
        PixelSampler::FirstRounds rounds;
        for (int row = firstTile / grid.tilesX; tileCount > 0 && row * grid.tilesX < end && !cancelRequested(cancel); row += rowsAtOnce) {
            const int first = std::max(firstTile, row * grid.tilesX);
            const int last = std::min(end, (row + rowsAtOnce) * grid.tilesX);  // tiles [first, last) now
            const auto refined = [&](int x, int y) {
                const int index = (y / grid.size) * grid.tilesX + x / grid.size;
                return index >= first && index < last;
            };
            // The pixels that a tile refined now reads: its own and its ring's.
            const auto needed = [&](int x, int y) {
                for (int ny = std::max(0, y - 1); ny <= std::min(settings_.height - 1, y + 1); ++ny) {
                    for (int nx = std::max(0, x - 1); nx <= std::min(settings_.width - 1, x + 1); ++nx) {
                        if (refined(nx, ny)) {
                            return true;
                        }
                    }
                }
                return false;
            };
            const int top = std::max(0, grid.tile(first).y0 - 1);
            const int bottom = std::min(settings_.height, grid.tile(last - 1).y1 + 1);
            rounds.reset(settings_.width, top, bottom);
            // The first rounds, by the tiles of the grid that hold them: each pixel in one tile.
            const int firstHolder = (top / grid.size) * grid.tilesX;
            const int holders = std::min(grid.count(), ((bottom - 1) / grid.size + 1) * grid.tilesX) - firstHolder;
            work += forFirstRoundsThenRefinement<PacketWork>(settings_, progress, cancel, firstHolder, holders, first, last - first, [&](const Tile& tile, TileWork& tileWork, PacketWork& packets) {
                sampler_.traceFirstRounds(tile, needed, traceBatch(tileWork, packets), rounds, cancel);
            }, [&](const Tile& tile, TileWork& tileWork, PacketWork& packets) {
                std::vector<PixelEstimate> pixels;
                sampler_.estimateTile(tile, settings_.width, settings_.height, rounds, traceBatch(tileWork, packets), pixels, cancel);
                std::size_t k = 0;
                for (int y = tile.y0; y < tile.y1; ++y) {
                    for (int x = tile.x0; x < tile.x1; ++x, ++k) {
                        store(x, y, pixels[k]);
                        tileWork.samples.addPixel(pixels[k].samples);
                    }
                }
            });
        }
    } else {
        work = forEachBlockInTiles<PacketWork>(settings_, progress, cancel, firstTile, tileCount, packetSide, [&](const Tile& block, TileWork& blockWork, PacketWork& packets) {
            PixelEstimate pixels[PixelSampler::maxBlockPixels];
            sampler_.estimateBlock(block, [&](const glm::vec2* positions, int count, glm::vec3* samples) {
                tracePrimaryPacket<Path>(positions, count, sampleCone_, packets, samples, blockWork.rays);
            }, pixels, cancel);
            int k = 0;
            for (int y = block.y0; y < block.y1; ++y) {
                for (int x = block.x0; x < block.x1; ++x, ++k) {
                    store(x, y, pixels[k]);
                }
            }
            blockWork.samples.addPixels(k, pixels[0].samples);  // a block's pixels take the same samples
        });
    }
    result.rays += work.rays;
    result.samples += work.samples;
    result.nanPixels += caughtNonFinite.load();
}

RenderResult Renderer::renderAov(Aov aov, const CancelFlag* cancel) const {
    RenderResult result;
    result.image = Image(settings_.width, settings_.height);
    if (aov == Aov::spp) {
        // Every sample of every pixel, as render() takes them, to count them.
        withShadingPath(shadingPathOf(effects_), [&](auto path) {
            renderPath<decltype(path)>(0, tileCount(), PixelValue::sampleCount, result, nullptr, cancel);
        });
        result.cancelled = cancelRequested(cancel);
        return result;
    }
    const TileWork work = forEachPixelInTiles(settings_, nullptr, cancel, 0, tileCount(), [&](int x, int y, RayCounters& counters) {
        const Ray ray = camera_.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
        ++counters.primary;
        SurfaceHit hit;
        const bool found = scene_.intersect(ray, infinity, hit);
        glm::vec3 value(0.0f);
        switch (aov) {
            case Aov::depth: value = glm::vec3(found ? hit.t : infinity); break;
            case Aov::normal: value = found ? hit.shadingNormal : glm::vec3(0.0f); break;
            case Aov::albedo:
                value = found ? scene_.material(hit.materialIndex).albedo(hit.uv) : settings_.background;
                break;
            case Aov::spp:
            case Aov::none: break;
        }
        result.image.at(x, y) = value;
        return 1;
    });
    result.rays = work.rays;
    result.samples = work.samples;
    result.cancelled = cancelRequested(cancel);
    return result;
}

glm::vec3 Renderer::radiance(const Ray& ray, int depth, RayCounters& rays) const {
    return withShadingPath(shadingPathOf(effects_),
                           [&](auto path) { return trace<decltype(path)>(ray, sampleCone_, depth, rays); });
}

glm::vec3 Renderer::adaptiveSampleRadiance(const glm::vec2& position, RayCounters& rays) const {
    return withShadingPath(shadingPathOf(effects_), [&](auto path) {
        return trace<decltype(path)>(camera_.generateRay(position.x, position.y), adaptiveCone_, 0, rays);
    });
}

template <class Path>
glm::vec3 Renderer::trace(const Ray& ray, const RayCone& cone, int depth, RayCounters& rays) const {
    SurfaceHit hit;
    if (!intersectOpaque<Path>(ray, cone, infinity, hit, rays)) {
        return settings_.background;
    }
    return shade<Path>(ray, cone, hit, depth, rays);
}

template <class Path>
void Renderer::tracePrimaryPacket(const glm::vec2* positions, int count, const RayCone& cone, PacketWork& work,
                                  glm::vec3* samples, RayCounters& rays, std::uint32_t* sampleRays) const {
    PacketLevel& level = work.level(0);
    camera_.generateRays(positions, count, level.rays.ray);
    for (int k = 0; k < count; ++k) {
        level.rays.tMax[k] = infinity;
        level.cones[k] = cone;
        level.laneRays[k] = 1;
    }
    level.rays.size = count;
    level.rays.active = firstLanes(count);
    rays.primary += static_cast<std::uint64_t>(count);
    traceLevel<Path>(work, 0, rays);
    std::copy(level.colors, level.colors + count, samples);
    if (sampleRays != nullptr) {
        std::copy(level.laneRays, level.laneRays + count, sampleRays);
    }
}

double Renderer::packetWorkBytes(int maxDepth) {
    return static_cast<double>(maxDepth + 1) * static_cast<double>(sizeof(PacketLevel));
}

Renderer::PacketLevel& Renderer::PacketWork::level(int depth) {
    while (levels_.size() <= static_cast<std::size_t>(depth)) {
        levels_.push_back(std::make_unique<PacketLevel>());
    }
    return *levels_[static_cast<std::size_t>(depth)];
}

template <class Path>
void Renderer::traceLevel(PacketWork& work, int depth, RayCounters& rays) const {
    PacketLevel& level = work.level(depth);
    RayPacket::Mask found = 0;
    if (depth > 0 && level.rays.size <= mostSingleSecondaryRays) {
        for (int i = 0; i < level.rays.size; ++i) {
            if (intersectOpaque<Path>(level.rays.ray[i], level.cones[i], infinity, level.hits[i], rays)) {
                found |= RayPacket::Mask{1} << i;
            }
        }
    } else {
        found = intersectOpaque<Path>(level.rays, level.cones, level.hits, rays);
    }
    shadeLevel<Path>(level, found, depth, rays);
    if constexpr (Path::reflection || Path::refraction) {
        int sent = 0;
        for (const int count : level.sentCount) {
            sent += count;
        }
        if (sent > 0) {  // else the next level is not made: levels are made as the rays first reach them
            traceSecondaryRays<Path>(work, depth, rays);
        }
    }
}

template <class Path>
void Renderer::traceSecondaryRays(PacketWork& work, int depth, RayCounters& rays) const {
    PacketLevel& level = work.level(depth);
    PacketLevel& next = work.level(depth + 1);  // `level` stays where it is: levels are not moved
    // The next packet's lanes [0, count) filled, all active. The count is kept here and given to
    // the packet when it is traced: the lanes' int stores (fromLane) may alias the packet's size,
    // which RayPacket::add would read back after each of them.
    int count = 0;
    const auto traceNext = [&] {
        next.rays.size = count;
        next.rays.active = firstLanes(count);
        traceLevel<Path>(work, depth + 1, rays);
        // Each lane's terms in slot order, as addMirrorAndGlass adds them: the packets take the rays
        // slot by slot, so a lane's ray of an earlier slot is added in an earlier packet or earlier
        // in the same one.
        for (int k = 0; k < count; ++k) {
            const int i = next.fromLane[k];
            level.colors[i] += next.from[k]->weighted(next.colors[k]);
            level.laneRays[i] += next.laneRays[k];
        }
        count = 0;
    };
    // Slot by slot, so that a packet holds the mirror rays together and the refracted rays together.
    for (int slot = 0; slot < secondarySlots; ++slot) {
        const int sent = level.sentCount[slot];
        for (int j = 0; j < sent; ++j) {
            const SecondaryRay& secondary = level.secondary[slot][j];
            next.cones[count] = secondary.cone;
            next.from[count] = &secondary;
            next.fromLane[count] = level.secondaryLane[slot][j];
            next.laneRays[count] = 1;
            next.rays.ray[count] = secondary.ray;
            next.rays.tMax[count] = infinity;
            if (++count == RayPacket::capacity) {
                traceNext();
            }
        }
    }
    if (count > 0) {
        traceNext();
    }
}

float Renderer::lookupFootprint(const Ray& ray, const RayCone& cone, const SurfaceHit& hit) const {
    return filterTextures_ ? uvFootprint(cone, hit, ray.direction) : 0.0f;
}

bool Renderer::cutAway(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, RayCounters& rays) const {
    const Material& material = scene_.material(hit.materialIndex);
    if (!material.opacityMap) {
        return false;
    }
    ++rays.textureLookups;
    return material.opacityMap->filteredOpacity(hit.uv, lookupFootprint(ray, cone, hit)) < 0.5f;
}

bool Renderer::continuePastCutouts(const Ray& ray, const RayCone& cone, float tMax, SurfaceHit& hit,
                                   RayCounters& rays) const {
    // Past each cut-out hit the ray goes on from just beyond the surface, with what is left of
    // tMax; hit.t is then the distance from the first origin.
    // Each step starts further along the ray; should rounding ever stall that, the hit is
    // taken as opaque rather than looped on.
    Ray onward = ray;
    float before = -1.0f;
    while (cutAway(ray, cone, hit, rays)) {
        onward.origin = offsetRayOriginToward(hit.point, hit.geometricNormal, ray.direction, scene_.scale());
        const float travelled = glm::length(onward.origin - ray.origin);
        if (!(travelled > before)) {
            break;
        }
        before = travelled;
        ++rays.cutout;
        if (!(travelled < tMax) || !scene_.intersect(onward, tMax - travelled, hit)) {
            return false;
        }
        hit.t += travelled;
    }
    return true;
}

template <class Path>
bool Renderer::intersectOpaque(const Ray& ray, const RayCone& cone, float tMax, SurfaceHit& hit,
                               RayCounters& rays) const {
    if (!scene_.intersect(ray, tMax, hit)) {
        return false;
    }
    if constexpr (Path::texture) {
        if (maps_[MapSlot::opacity]) {
            return continuePastCutouts(ray, cone, tMax, hit, rays);
        }
    }
    return true;
}

template <class Path>
RayPacket::Mask Renderer::intersectOpaque(const RayPacket& packet, const RayCone* cones, SurfaceHit* hits,
                                          RayCounters& rays) const {
    RayPacket::Mask found = scene_.intersect(packet, hits);
    if constexpr (Path::texture) {
        if (maps_[MapSlot::opacity]) {
            for (RayPacket::Mask m = found; m != 0; m &= m - 1) {
                const int i = __builtin_ctzll(m);
                if (!continuePastCutouts(packet.ray[i], cones != nullptr ? cones[i] : RayCone{}, packet.tMax[i], hits[i],
                                         rays)) {
                    found &= ~(RayPacket::Mask{1} << i);
                }
            }
        }
    }
    return found;
}

template <class Path>
bool Renderer::occludedOpaque(const Ray& ray, float tMax, RayCounters& rays) const {
    if constexpr (Path::texture) {
        if (maps_[MapSlot::opacity]) {
            // Shadow rays carry no cone: their cut-outs are looked up at a point (level 0).
            SurfaceHit hit;
            return intersectOpaque<Path>(ray, RayCone{}, tMax, hit, rays);
        }
    }
    return scene_.occluded(ray, tMax);
}

template <class Path>
RayPacket::Mask Renderer::occludedOpaque(const RayPacket& packet, RayCounters& rays) const {
    if constexpr (Path::texture) {
        if (maps_[MapSlot::opacity]) {
            SurfaceHit hits[RayPacket::capacity];
            return intersectOpaque<Path>(packet, nullptr, hits, rays);
        }
    }
    return scene_.occluded(packet);
}

void Renderer::lookUpMaps(const Material& material, SurfaceHit& hit, float uvWidth, SurfaceLook& look,
                          RayCounters& rays) const {
    const glm::vec2 uv = hit.uv;
    const auto lookUp = [&](const std::shared_ptr<const Texture>& map, bool on) -> const Texture* {
        if (!on || !map) {
            return nullptr;
        }
        ++rays.textureLookups;
        return map.get();
    };
    if (const Texture* map = lookUp(material.texture, maps_[MapSlot::diffuse])) {
        look.albedo = map->filtered(uv, uvWidth);
    }
    if (const Texture* map = lookUp(material.ambientOcclusionMap, maps_[MapSlot::ambientOcclusion])) {
        look.ambientOcclusion = glm::vec3(map->filtered(uv, uvWidth).x);
    }
    if (const Texture* map = lookUp(material.specularMap, maps_[MapSlot::specular])) {
        look.specular = map->filtered(uv, uvWidth);
    }
    if (const Texture* map = lookUp(material.roughnessMap, maps_[MapSlot::roughness])) {
        look.shininess = blinnPhongExponent(map->filtered(uv, uvWidth).x);
    }
    if (const Texture* map = lookUp(material.shininessMap, maps_[MapSlot::shininess])) {
        look.shininess = std::min(maxShininess, look.shininess * std::max(0.0f, map->filtered(uv, uvWidth).x));
    }
    const bool normalMapped = maps_[MapSlot::normal] && material.normalMap;
    const bool bumped = maps_[MapSlot::bump] && material.bumpMap;
    if (normalMapped || bumped) {
        // The maps tilt the outward normal; the hit's normals face the ray.
        glm::vec3 outward = hit.frontFace ? hit.shadingNormal : -hit.shadingNormal;
        if (const Texture* map = lookUp(material.normalMap, maps_[MapSlot::normal])) {
            // Filtered, then renormalized (applyNormalMap): the mean of unit normals is shorter than 1.
            glm::vec3 local = 2.0f * map->filtered(uv, uvWidth) - 1.0f;
            if (material.normalConvention == NormalMapConvention::directx) {
                local.y = -local.y;
            }
            outward = applyNormalMap(outward, hit, local);
        }
        if (bumped) {
            outward = applyBumpMap(outward, hit, *material.bumpMap, material.bumpScale, uvWidth, rays);
        }
        hit.shadingNormal = hit.frontFace ? outward : -outward;
    }
}

bool Renderer::towardPointLight(const PointLight& light, const SurfaceHit& hit, LightDirection& toward) {
    const glm::vec3 toLight = light.position - hit.point;
    const float distanceSquared = glm::dot(toLight, toLight);
    if (!(distanceSquared > 0.0f)) {
        return false;
    }
    const glm::vec3 l = toLight / std::sqrt(distanceSquared);
    const float cosine = glm::dot(hit.shadingNormal, l);
    if (glm::dot(hit.geometricNormal, l) <= 0.0f || cosine <= 0.0f) {
        return false;
    }
    toward = {l, cosine, distanceSquared};
    return true;
}

void Renderer::addPointLight(const PointLight& light, const LightDirection& toward, const Ray& ray,
                             ShadingPoint& point) const {
    // Without falloff (a preview) the light gives every surface facing it the irradiance it
    // gives one at unit distance.
    const glm::vec3 irradiance =
        effects_.on(Effect::lightFalloff) ? light.irradianceAt(toward.distanceSquared) : light.color * light.intensity;
    point.diffuse += point.look.albedo * (toward.cosine * irradiance);
    const glm::vec3 halfway = glm::normalize(toward.unit - ray.direction);
    const float highlight = std::max(0.0f, glm::dot(point.hit.shadingNormal, halfway));
    point.specular += point.look.specular * (std::pow(highlight, point.look.shininess) * irradiance);
}

template <class Path>
glm::vec3 Renderer::areaLighting(const Ray& ray, const SurfaceHit& hit, const SurfaceLook& look,
                                 const glm::vec3& shadowOrigin, glm::vec3& specular, RayCounters& rays) const {
    const AreaLights& lights = scene_.areaLights();
    glm::vec3 diffuse(0.0f);
    if (lights.empty()) {
        return diffuse;
    }
    // An n x n jittered grid over [0, 1)^2, which AreaLights::sample spreads over the emitters.
    Random random = lightSampleGenerator(settings_.seed, ray);
    const int side = lightSamplesPerSide_;
    const float weight = inversePi / static_cast<float>(side * side);
    for (int j = 0; j < side; ++j) {
        for (int i = 0; i < side; ++i) {
            const glm::vec2 u((static_cast<float>(i) + random.nextFloat()) / static_cast<float>(side),
                              (static_cast<float>(j) + random.nextFloat()) / static_cast<float>(side));
            AreaLightSample light;
            if (!lights.sample(hit.point, u, light)) {
                continue;
            }
            const float cosine = glm::dot(hit.shadingNormal, light.direction);
            if (glm::dot(hit.geometricNormal, light.direction) <= 0.0f || cosine <= 0.0f) {
                continue;
            }
            // The shadow ray ends just short of the emitter, offset off its surface toward the
            // shading point as a ray leaving the emitter would be, so that it cannot hit the emitter.
            const glm::vec3 target = offsetRayOrigin(light.point, light.normal, scene_.scale());
            const glm::vec3 shadowSpan = target - shadowOrigin;
            const float shadowLength = glm::length(shadowSpan);
            if (!(shadowLength > 0.0f)) {
                continue;
            }
            ++rays.areaShadow;
            if (occludedOpaque<Path>({shadowOrigin, shadowSpan / shadowLength}, shadowLength, rays)) {
                continue;
            }
            const glm::vec3 irradiance = light.irradiance * weight;
            diffuse += look.albedo * (cosine * irradiance);
            const glm::vec3 halfway = glm::normalize(light.direction - ray.direction);
            const float highlight = std::max(0.0f, glm::dot(hit.shadingNormal, halfway));
            specular += look.specular * (std::pow(highlight, look.shininess) * irradiance);
        }
    }
    return diffuse;
}

template <class Path>
void Renderer::beginShading(const Ray& ray, const RayCone& cone, const SurfaceHit& surface, ShadingPoint& point,
                            RayCounters& rays) const {
    const Material& material = scene_.material(surface.materialIndex);
    point.material = &material;
    // Without texture lookups every material shows its constants (a textured one its `diffuse` color).
    point.hit = surface;
    point.look = {material.diffuse, glm::vec3(1.0f), material.specular, material.shininess};
    if constexpr (Path::texture) {
        if (looksUpMaps_[static_cast<std::size_t>(surface.materialIndex)] != 0) {
            lookUpMaps(material, point.hit, lookupFootprint(ray, cone, surface), point.look, rays);
        }
    }
    // Shadow rays leave on the side the camera ray came from: a light behind the surface's
    // geometric plane cannot light this side, whatever the shading normal says.
    point.shadowOrigin = Path::shadows || Path::areaLights
                             ? offsetRayOrigin(surface.point, surface.geometricNormal, scene_.scale())
                             : surface.point;
    point.diffuse = glm::vec3(0.0f);
    point.specular = glm::vec3(0.0f);
}

template <class Path>
glm::vec3 Renderer::shade(const Ray& ray, const RayCone& cone, const SurfaceHit& surface, int depth,
                          RayCounters& rays) const {
    ShadingPoint point;
    beginShading<Path>(ray, cone, surface, point, rays);
    for (const PointLight& light : effects_.lights) {
        LightDirection toward;
        if (!towardPointLight(light, point.hit, toward)) {
            continue;
        }
        if constexpr (Path::shadows) {
            const ShadowRay shadow = shadowRayTo(point.shadowOrigin, light.position);
            ++rays.shadow;
            if (occludedOpaque<Path>(shadow.ray, shadow.length, rays)) {
                continue;
            }
        }
        addPointLight(light, toward, ray, point);
    }
    return finishShading<Path>(ray, cone, surface, point, depth, rays);
}

template <class Path>
void Renderer::shadeLevel(PacketLevel& level, RayPacket::Mask found, int depth, RayCounters& rays) const {
    const RayPacket& packet = level.rays;
    for (int& sent : level.sentCount) {
        sent = 0;
    }
    for (int i = 0; i < packet.size; ++i) {
        if ((found >> i & 1) == 0) {
            level.colors[i] = settings_.background;
        }
    }
    if (found == 0) {
        return;
    }
    ShadingPoint* points = level.points;
    for (RayPacket::Mask m = found; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        beginShading<Path>(packet.ray[i], level.cones[i], level.hits[i], points[i], rays);
    }
    // Light by light, as shade() adds them; the lanes that face a light send their shadow rays
    // toward it as one packet.
    for (const PointLight& light : effects_.lights) {
        if constexpr (!Path::shadows) {
            for (RayPacket::Mask m = found; m != 0; m &= m - 1) {
                const int i = __builtin_ctzll(m);
                LightDirection toward;
                if (towardPointLight(light, points[i].hit, toward)) {
                    addPointLight(light, toward, packet.ray[i], points[i]);
                }
            }
        } else {
            RayPacket& shadows = level.shadows;
            int* lane = level.shadowLane;
            LightDirection* toward = level.toward;
            // Lanes [0, count) filled, all active; counted here, as in traceSecondaryRays.
            int count = 0;
            for (RayPacket::Mask m = found; m != 0; m &= m - 1) {
                const int i = __builtin_ctzll(m);
                if (towardPointLight(light, points[i].hit, toward[count])) {
                    const ShadowRay shadow = shadowRayTo(points[i].shadowOrigin, light.position);
                    lane[count] = i;
                    ++level.laneRays[i];
                    shadows.ray[count] = shadow.ray;
                    shadows.tMax[count] = shadow.length;
                    ++count;
                }
            }
            shadows.size = count;
            shadows.active = firstLanes(count);
            if (count == 0) {
                continue;
            }
            rays.shadow += static_cast<std::uint64_t>(shadows.size);
            RayPacket::Mask blocked = 0;
            if (depth > 0 && shadows.size <= mostSingleSecondaryRays) {
                for (int k = 0; k < shadows.size; ++k) {
                    blocked |= occludedOpaque<Path>(shadows.ray[k], shadows.tMax[k], rays) ? RayPacket::Mask{1} << k : 0;
                }
            } else {
                blocked = occludedOpaque<Path>(shadows, rays);
            }
            for (int k = 0; k < shadows.size; ++k) {
                if ((blocked >> k & 1) == 0) {
                    addPointLight(light, toward[k], packet.ray[lane[k]], points[lane[k]]);
                }
            }
        }
    }
    for (RayPacket::Mask m = found; m != 0; m &= m - 1) {
        const int i = __builtin_ctzll(m);
        const std::uint64_t areaShadowsBefore = rays.areaShadow;
        level.colors[i] = localShading<Path>(packet.ray[i], level.hits[i], points[i], rays);
        level.laneRays[i] += static_cast<std::uint32_t>(rays.areaShadow - areaShadowsBefore);
        if constexpr (Path::reflection || Path::refraction) {
            if (depth < settings_.maxDepth) {
                forEachSecondaryRay<Path>(packet.ray[i], level.cones[i], points[i].hit, *points[i].material, rays,
                                          [&](int slot, const SecondaryRay& secondary) {
                    const int j = level.sentCount[slot]++;
                    level.secondary[slot][j] = secondary;
                    level.secondaryLane[slot][j] = i;
                });
            }
        }
    }
}

template <class Path>
glm::vec3 Renderer::finishShading(const Ray& ray, const RayCone& cone, const SurfaceHit& surface, ShadingPoint& point,
                                  int depth, RayCounters& rays) const {
    glm::vec3 color = localShading<Path>(ray, surface, point, rays);
    if constexpr (Path::reflection || Path::refraction) {
        if (depth < settings_.maxDepth) {
            addMirrorAndGlass<Path>(ray, cone, point.hit, *point.material, depth, color, rays);
        }
    }
    return color;
}

template <class Path>
glm::vec3 Renderer::localShading(const Ray& ray, const SurfaceHit& surface, ShadingPoint& point,
                                 RayCounters& rays) const {
    if constexpr (Path::areaLights) {
        point.diffuse += areaLighting<Path>(ray, point.hit, point.look, point.shadowOrigin, point.specular, rays);
    }
    const Material& material = *point.material;
    const float localWeight = 1.0f - material.reflectivity - material.transparency;
    glm::vec3 color = settings_.ambient * material.ambient * point.look.ambientOcclusion * point.look.albedo;
    color += point.diffuse;
    // An emitter is seen from its emitting side only, the side it lights (AreaLights).
    return localWeight * color + point.specular + (surface.frontFace ? material.emission : glm::vec3(0.0f));
}

template <class Path>
void Renderer::addMirrorAndGlass(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, const Material& material,
                                 int depth, glm::vec3& color, RayCounters& rays) const {
    forEachSecondaryRay<Path>(ray, cone, hit, material, rays, [&](int, const SecondaryRay& secondary) {
        color += secondary.weighted(trace<Path>(secondary.ray, secondary.cone, depth + 1, rays));
    });
}

template <class Path, class Send>
void Renderer::forEachSecondaryRay(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, const Material& material,
                                   RayCounters& rays, Send&& send) const {
    const glm::vec3& n = hit.shadingNormal;
    const glm::vec3& ng = hit.geometricNormal;
    const auto reflection = [&](float weight) {
        const glm::vec3 mirrored = reflect(ray.direction, n);
        // A shading normal can tilt the mirror direction below the geometric surface; fall back to
        // the geometric normal there rather than send a ray into the surface.
        const glm::vec3 direction = glm::dot(mirrored, ng) > 0.0f ? mirrored : reflect(ray.direction, ng);
        ++rays.reflection;
        return SecondaryRay{{offsetRayOriginToward(hit.point, ng, direction, scene_.scale()), direction},
                            cone.reflected(hit.t), weight, nullptr};
    };

    if constexpr (Path::reflection) {
        if (material.reflectivity > 0.0f) {
            send(mirrorSlot, reflection(material.reflectivity));
        }
    }
    if (material.transparency > 0.0f) {
        // Entering when the ray meets the outward side; leaving otherwise (the normals already face
        // the incoming ray, so the same formulas serve both with eta inverted).
        const float eta = hit.frontFace ? 1.0f / material.ior : material.ior;
        const float cosIncident = std::min(1.0f, std::max(0.0f, -glm::dot(ray.direction, n)));
        const float reflectance = fresnelDielectric(cosIncident, eta);
        if constexpr (Path::reflection) {
            if (reflectance > 0.0f) {
                // The same ray as the mirror one when the material has both: traced (and counted)
                // once for each term, as each is its own term of the color.
                send(fresnelReflectionSlot, reflection(material.transparency * reflectance));
            }
        }
        if constexpr (Path::refraction) {
            glm::vec3 refracted;
            if (reflectance < 1.0f && refract(ray.direction, n, eta, refracted)) {
                ++rays.refraction;
                send(refractionSlot, SecondaryRay{{offsetRayOriginToward(hit.point, ng, refracted, scene_.scale()), refracted},
                                     cone.refracted(hit.t, eta), material.transparency * (1.0f - reflectance),
                                     &material.transmissionFilter});
            }
        }
    }
}

void mapAovForDisplay(Aov aov, Image& image) {
    if (aov == Aov::normal) {
        for (int y = 0; y < image.height(); ++y) {
            for (int x = 0; x < image.width(); ++x) {
                image.at(x, y) = image.at(x, y) * 0.5f + 0.5f;
            }
        }
    } else if (aov == Aov::spp) {
        float most = 0.0f;
        for (int y = 0; y < image.height(); ++y) {
            for (int x = 0; x < image.width(); ++x) {
                most = std::max(most, image.at(x, y).x);
            }
        }
        for (int y = 0; y < image.height(); ++y) {
            for (int x = 0; x < image.width(); ++x) {
                image.at(x, y) = most > 0.0f ? image.at(x, y) / most : glm::vec3(0.0f);
            }
        }
    } else if (aov == Aov::depth) {
        float farthest = 0.0f;
        for (int y = 0; y < image.height(); ++y) {
            for (int x = 0; x < image.width(); ++x) {
                if (std::isfinite(image.at(x, y).x)) {
                    farthest = std::max(farthest, image.at(x, y).x);
                }
            }
        }
        for (int y = 0; y < image.height(); ++y) {
            for (int x = 0; x < image.width(); ++x) {
                const float t = image.at(x, y).x;
                image.at(x, y) = glm::vec3(std::isfinite(t) && farthest > 0.0f ? t / farthest : 1.0f);
            }
        }
    }
}

}  // namespace tessera
