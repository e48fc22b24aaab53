#pragma once

#include "tessera/CancelFlag.hpp"
#include "tessera/Camera.hpp"
#include "tessera/Effects.hpp"
#include "tessera/Image.hpp"
#include "tessera/Scene.hpp"
#include "tessera/Stats.hpp"

#include <cstdint>

namespace tessera {

class ProgressReporter;

// The deepest recursion a scene may ask for. Each level can branch into a reflected and a refracted
// ray, so the work is bounded by the scene's geometry rather than 2^depth, but the call stack is not.
constexpr int maxRecursionDepth = 64;

struct RenderSettings {
    int width = 800;
    int height = 600;
    int spp = 1;           // samples per pixel: a perfect square n * n (the jittered grid)
    bool jitter = true;    // false: each sample at the center of its grid cell
    int tileSize = 16;     // square tiles, in pixels
    int threads = 0;       // 0: OpenMP's default (all cores)
    int maxDepth = 5;      // reflection/refraction bounces after the primary hit
    std::uint64_t seed = 0;
    glm::vec3 ambient{0.05f};    // ambient light
    glm::vec3 background{0.0f};  // radiance of rays that leave the scene
    float exposure = 0.0f;       // stops: the image is scaled by 2^exposure before encoding
};

// Arbitrary output variables, written instead of the beauty image from each pixel's center ray.
enum class Aov { none, depth, normal, albedo };

struct RenderResult {
    Image image;
    RayCounters rays;
    std::uint64_t nanPixels = 0;
    bool cancelled = false;  // the CancelFlag stopped the render: the image is incomplete
};

// A Whitted-style ray tracer (Whitted 1980, "An Improved Illumination Model for Shaded Display"):
// Blinn-Phong local shading under point lights with hard shadows, mirror reflection, and Fresnel
// refraction, rendered in square tiles by OpenMP threads with jittered-grid supersampling.
// It traces only the effects of its EffectSet: render() picks, once, a shading path compiled for
// that set's shadows, reflection, refraction and texture, which holds no code for the others.
class Renderer {
public:
    // Contract: the settings passed SceneLoader's checks (spp a perfect square, sizes > 0).
    // Traces the effects the scene needs (analyzeEffects with no requests).
    Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings);
    // Contract: `effects` was analyzed for this scene and these settings.
    Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings, EffectSet effects);

    // A request on `cancel` stops the render within one pixel per thread; the result then says
    // `cancelled` and its image must not be used.
    RenderResult render(ProgressReporter* progress = nullptr, const CancelFlag* cancel = nullptr) const;
    // Depth: hit distance along the unit eye ray (+inf on a miss). Normal: world shading normal
    // (0 on a miss). Albedo: the material's albedo at the hit (background on a miss).
    RenderResult renderAov(Aov aov, const CancelFlag* cancel = nullptr) const;

    // Radiance arriving along `ray`, which has bounced `depth` times.
    glm::vec3 radiance(const Ray& ray, int depth, RayCounters& rays) const;

    int tileCount() const;
    int samplesPerPixel() const { return samplesPerSide_ * samplesPerSide_; }  // 1 without anti-aliasing
    const Camera& camera() const { return camera_; }
    const EffectSet& effects() const { return effects_; }

private:
    // `Path` is a ShadingPath (Renderer.cpp): the effects compiled in, as constants.
    template <class Path>
    RenderResult renderPath(ProgressReporter* progress, const CancelFlag* cancel) const;
    template <class Path>
    glm::vec3 trace(const Ray& ray, int depth, RayCounters& rays) const;
    template <class Path>
    glm::vec3 shade(const Ray& ray, const SurfaceHit& hit, int depth, RayCounters& rays) const;
    // Adds the reflected and refracted terms of a hit at `depth` < max_depth to `color`.
    template <class Path>
    void addMirrorAndGlass(const Ray& ray, const SurfaceHit& hit, const Material& material, int depth,
                           glm::vec3& color, RayCounters& rays) const;
    template <class Path>
    glm::vec3 directLighting(const Ray& ray, const SurfaceHit& hit, const Material& material,
                             const glm::vec3& albedo, glm::vec3& specular, RayCounters& rays) const;

    const Scene& scene_;
    RenderSettings settings_;
    Camera camera_;
    EffectSet effects_;
    int samplesPerSide_;  // of the n x n grid per pixel
};

// Maps an AOV image to [0, 1] for 8-bit formats: normals n -> n / 2 + 1/2; depth -> t / (largest
// finite t), misses white. Albedo is left as it is (it is sRGB-encoded like a color).
void mapAovForDisplay(Aov aov, Image& image);

}  // namespace tessera
