#pragma once

#include "tessera/core/Image.hpp"
#include "tessera/render/CancelFlag.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/RayCone.hpp"
#include "tessera/render/RayCounters.hpp"
#include "tessera/render/RenderProgress.hpp"
#include "tessera/scene/Camera.hpp"
#include "tessera/scene/RenderSettings.hpp"
#include "tessera/scene/Scene.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace tessera {

// A material's shading values at one hit, after its texture maps.
struct SurfaceLook {
    glm::vec3 albedo{0.8f};
    glm::vec3 ambientOcclusion{1.0f};
    glm::vec3 specular{0.0f};
    float shininess = 32.0f;
};

// Which kinds of texture map the render applies, by MapSlot, from its EffectSet.
struct MapSwitches {
    std::array<bool, mapSlotCount> applied{};
    bool operator[](MapSlot slot) const { return applied[static_cast<std::size_t>(slot)]; }
    bool any() const {
        for (const bool on : applied) {
            if (on) {
                return true;
            }
        }
        return false;
    }
};

// Arbitrary output variables, written instead of the beauty image: depth, normal and albedo from
// each pixel's center ray; spp the samples each pixel takes (all of them traced, as render() does).
enum class Aov { none, depth, normal, albedo, spp };

struct RenderResult {
    Image image;
    RayCounters rays;
    SampleTally samples;  // the samples each pixel took
    std::uint64_t nanPixels = 0;
    bool cancelled = false;  // the CancelFlag stopped the render: the image is incomplete
};

// A Whitted-style ray tracer (Whitted 1980, "An Improved Illumination Model for Shaded Display"):
// Blinn-Phong local shading under point lights with hard shadows and area lights (emitters) with
// soft ones, mirror reflection, and Fresnel refraction, rendered in square tiles by OpenMP threads
// with jittered-grid supersampling, uniform or adaptive (PixelSampler).
// It traces only the effects of its EffectSet: render() picks, once, a shading path compiled for
// that set's shadows, reflection, refraction, texture lookups (any map) and area lights, which holds
// no code for the others.
class Renderer {
public:
    // Contract: the settings passed SceneLoader's checks (spp a perfect square, sizes > 0).
    // Traces the effects the scene needs (analyzeEffects with no requests).
    Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings);
    // Contract: `effects` was analyzed for this scene and these settings.
    Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings, EffectSet effects);

    // A request on `cancel` stops the render within one pixel per thread; the result then says
    // `cancelled` and its image must not be used.
    RenderResult render(RenderProgress* progress = nullptr, const CancelFlag* cancel = nullptr) const;
    // Renders tiles [firstTile, firstTile + count) of the tile grid (rows of tiles from the top
    // left, tileCount() in all) into `result.image`, which must have the image's size, and adds
    // their rays and non-finite pixels to `result`. The other pixels are left as they are. Every
    // pixel comes out as render() makes it, so images assembled from tiles rendered anywhere
    // (distributed rendering) are bit-identical to render()'s. `cancel` as for render().
    void renderTiles(int firstTile, int count, RenderResult& result, RenderProgress* progress = nullptr,
                     const CancelFlag* cancel = nullptr) const;
    // Depth: hit distance along the unit eye ray (+inf on a miss). Normal: world shading normal
    // (0 on a miss). Albedo: the material's albedo at the hit (background on a miss). Spp: the
    // number of samples the pixel takes in render(), in every channel.
    RenderResult renderAov(Aov aov, const CancelFlag* cancel = nullptr) const;

    // Radiance arriving along `ray`, which has bounced `depth` times, with a camera sample's ray cone.
    glm::vec3 radiance(const Ray& ray, int depth, RayCounters& rays) const;

    int tileCount() const;
    // The uniform grid's samples per pixel, or adaptive sampling's first grid; 1 without anti-aliasing.
    int samplesPerPixel() const { return sampler_.fewestSamples(); }
    const PixelSampler& sampler() const { return sampler_; }
    const Camera& camera() const { return camera_; }
    const EffectSet& effects() const { return effects_; }
    const RenderSettings& settings() const { return settings_; }

private:
    // What renderPath writes into a pixel: its radiance, or the number of samples it took.
    enum class PixelValue { radiance, sampleCount };
    // `Path` is a ShadingPath (Renderer.cpp): the effects compiled in, as constants.
    template <class Path>
    void renderPath(int firstTile, int tileCount, PixelValue value, RenderResult& result, RenderProgress* progress,
                    const CancelFlag* cancel) const;
    // `cone` is the ray's (RayCone), for the footprints of its texture lookups.
    template <class Path>
    glm::vec3 trace(const Ray& ray, const RayCone& cone, int depth, RayCounters& rays) const;
    // The closest hit that a cut-out (opacity map) does not let the ray through, for 0 < t < tMax.
    template <class Path>
    bool intersectOpaque(const Ray& ray, const RayCone& cone, float tMax, SurfaceHit& hit, RayCounters& rays) const;
    // Whether anything opaque blocks the ray for 0 < t < tMax.
    template <class Path>
    bool occludedOpaque(const Ray& ray, float tMax, RayCounters& rays) const;
    // Whether the opacity map of the hit's material lets rays through at the hit.
    bool cutAway(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, RayCounters& rays) const;
    template <class Path>
    glm::vec3 shade(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, int depth, RayCounters& rays) const;
    // Adds the reflected and refracted terms of a hit at `depth` < max_depth to `color`.
    template <class Path>
    void addMirrorAndGlass(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, const Material& material,
                           int depth, glm::vec3& color, RayCounters& rays) const;
    template <class Path>
    glm::vec3 directLighting(const Ray& ray, const SurfaceHit& hit, const SurfaceLook& look, glm::vec3& specular,
                             RayCounters& rays) const;
    // The diffuse light the area lights give the hit, adding their highlights to `specular`;
    // shadow rays leave from `shadowOrigin`.
    template <class Path>
    glm::vec3 areaLighting(const Ray& ray, const SurfaceHit& hit, const SurfaceLook& look, const glm::vec3& shadowOrigin,
                           glm::vec3& specular, RayCounters& rays) const;
    // The material's values at the hit, its maps applied over a footprint `uvWidth` across (0: at a
    // point); normal and bump maps change hit.shadingNormal.
    SurfaceLook lookUpMaps(const Material& material, SurfaceHit& hit, float uvWidth, RayCounters& rays) const;
    // The footprint of the ray's texture lookups at the hit (uvFootprint), or 0 without texture filtering.
    float lookupFootprint(const Ray& ray, const RayCone& cone, const SurfaceHit& hit) const;

    const Scene& scene_;
    RenderSettings settings_;
    Camera camera_;
    EffectSet effects_;
    PixelSampler sampler_;  // where each pixel's samples go
    int lightSamplesPerSide_;  // of the n x n grid of light samples per shading point
    MapSwitches maps_;    // which map kinds the effects let shading apply
    RayCone sampleCone_;  // of each camera sample's ray
    bool filterTextures_;  // Effect::textureFiltering: lookups over each ray cone's footprint
};

// Maps an AOV image to [0, 1] for 8-bit formats: normals n -> n / 2 + 1/2; depth -> t / (largest
// finite t), misses white; spp -> count / (largest count). Albedo is left as it is (it is
// sRGB-encoded like a color).
void mapAovForDisplay(Aov aov, Image& image);

}  // namespace tessera
