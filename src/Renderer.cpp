#include "tessera/Renderer.hpp"

#include "tessera/Progress.hpp"
#include "tessera/Random.hpp"
#include "tessera/Tiles.hpp"

#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace tessera {

namespace {

constexpr float infinity = std::numeric_limits<float>::infinity();

bool isFinite(const glm::vec3& c) {
    return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

int gridSide(int spp) {
    return static_cast<int>(std::lround(std::sqrt(static_cast<double>(spp))));
}

bool cancelRequested(const CancelFlag* cancel) {
    return cancel != nullptr && cancel->requested();
}

// Runs `renderPixel(x, y, counters)` for every pixel, tile by tile, and sums the per-tile counters.
// Once `cancel` is requested, each thread stops at its next pixel and skips the tiles left (an
// OpenMP loop cannot be left early, but its remaining iterations then cost nothing). A pixel is the
// unit of delay: its samples are not interrupted.
template <class RenderPixel>
RayCounters forEachPixelInTiles(const RenderSettings& settings, ProgressReporter* progress, const CancelFlag* cancel,
                                RenderPixel&& renderPixel) {
    RayCounters total;
    forEachTile(TileGrid(settings.width, settings.height, settings.tileSize), settings.threads, [&](const Tile& tile) {
        RayCounters counters;
        for (int y = tile.y0; y < tile.y1; ++y) {
            for (int x = tile.x0; x < tile.x1; ++x) {
                if (cancelRequested(cancel)) {
                    return;
                }
                renderPixel(x, y, counters);
            }
        }
#pragma omp critical(tessera_ray_counters)
        total += counters;
        if (progress != nullptr) {
            progress->tileFinished(counters.total());
        }
    });
    return total;
}

// The effects a shading path traces, as compile-time constants: a path without an effect holds no
// code for it, so that no ray pays a branch for work the render does not need.
template <bool Shadows, bool Reflection, bool Refraction, bool Texture>
struct ShadingPath {
    static constexpr bool shadows = Shadows;
    static constexpr bool reflection = Reflection;
    static constexpr bool refraction = Refraction;
    static constexpr bool texture = Texture;
};

// Calls visit(ShadingPath<on[0], on[1], on[2], on[3]>{}), choosing among the 16 instantiations by
// one flag at a time (the flags already chosen are `Chosen`).
template <bool... Chosen, class Visit>
decltype(auto) withShadingPath(const std::array<bool, 4>& on, Visit&& visit) {
    if constexpr (sizeof...(Chosen) == 4) {
        return visit(ShadingPath<Chosen...>{});
    } else {
        return on[sizeof...(Chosen)] ? withShadingPath<Chosen..., true>(on, std::forward<Visit>(visit))
                                     : withShadingPath<Chosen..., false>(on, std::forward<Visit>(visit));
    }
}

std::array<bool, 4> shadingPathOf(const EffectSet& effects) {
    return {effects.on(Effect::shadows), effects.on(Effect::reflection), effects.on(Effect::refraction),
            effects.on(Effect::texture)};
}

}  // namespace

Renderer::Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings)
    : Renderer(scene, camera, settings, analyzeEffects(scene, settings)) {}

Renderer::Renderer(const Scene& scene, const CameraSettings& camera, const RenderSettings& settings, EffectSet effects)
    : scene_(scene),
      settings_(settings),
      camera_(camera, settings.width, settings.height),
      effects_(std::move(effects)),
      samplesPerSide_(effects_.on(Effect::antiAliasing) ? gridSide(settings.spp) : 1) {}

int Renderer::tileCount() const {
    return TileGrid(settings_.width, settings_.height, settings_.tileSize).count();
}

RenderResult Renderer::render(ProgressReporter* progress, const CancelFlag* cancel) const {
    return withShadingPath(shadingPathOf(effects_),
                           [&](auto path) { return renderPath<decltype(path)>(progress, cancel); });
}

template <class Path>
RenderResult Renderer::renderPath(ProgressReporter* progress, const CancelFlag* cancel) const {
    RenderResult result;
    result.image = Image(settings_.width, settings_.height);
    const int side = samplesPerSide_;
    const float exposureScale = std::exp2(settings_.exposure);
    std::vector<unsigned char> caughtNonFinite(static_cast<std::size_t>(settings_.width) *
                                               static_cast<std::size_t>(settings_.height), 0);

    result.rays = forEachPixelInTiles(settings_, progress, cancel, [&](int x, int y, RayCounters& counters) {
        Random random = Random::forPixel(settings_.seed, x, y);
        glm::vec3 sum(0.0f);
        int finiteSamples = 0;
        // An n x n grid over the pixel; with jitter each sample lies uniformly inside its cell
        // (stratified sampling), without it at the cell's center. One sample is the pixel center.
        for (int j = 0; j < side; ++j) {
            for (int i = 0; i < side; ++i) {
                const bool jittered = settings_.jitter && side > 1;
                const float offsetX = jittered ? random.nextFloat() : 0.5f;
                const float offsetY = jittered ? random.nextFloat() : 0.5f;
                const float sx = static_cast<float>(x) + (static_cast<float>(i) + offsetX) / static_cast<float>(side);
                const float sy = static_cast<float>(y) + (static_cast<float>(j) + offsetY) / static_cast<float>(side);
                ++counters.primary;
                const glm::vec3 sample = trace<Path>(camera_.generateRay(sx, sy), 0, counters);
                if (isFinite(sample)) {
                    sum += sample;
                    ++finiteSamples;
                } else {
                    caughtNonFinite[static_cast<std::size_t>(y) * static_cast<std::size_t>(settings_.width) +
                                    static_cast<std::size_t>(x)] = 1;
                }
            }
        }
        const glm::vec3 mean = finiteSamples > 0 ? sum / static_cast<float>(finiteSamples) : glm::vec3(0.0f);
        result.image.at(x, y) = mean * exposureScale;
    });
    result.nanPixels = static_cast<std::uint64_t>(std::count(caughtNonFinite.begin(), caughtNonFinite.end(), 1));
    result.cancelled = cancelRequested(cancel);
    return result;
}

RenderResult Renderer::renderAov(Aov aov, const CancelFlag* cancel) const {
    RenderResult result;
    result.image = Image(settings_.width, settings_.height);
    result.rays = forEachPixelInTiles(settings_, nullptr, cancel, [&](int x, int y, RayCounters& counters) {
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
            case Aov::none: break;
        }
        result.image.at(x, y) = value;
    });
    result.cancelled = cancelRequested(cancel);
    return result;
}

glm::vec3 Renderer::radiance(const Ray& ray, int depth, RayCounters& rays) const {
    return withShadingPath(shadingPathOf(effects_), [&](auto path) { return trace<decltype(path)>(ray, depth, rays); });
}

template <class Path>
glm::vec3 Renderer::trace(const Ray& ray, int depth, RayCounters& rays) const {
    SurfaceHit hit;
    if (!scene_.intersect(ray, infinity, hit)) {
        return settings_.background;
    }
    return shade<Path>(ray, hit, depth, rays);
}

template <class Path>
glm::vec3 Renderer::directLighting(const Ray& ray, const SurfaceHit& hit, const Material& material,
                                   const glm::vec3& albedo, glm::vec3& specular, RayCounters& rays) const {
    glm::vec3 diffuse(0.0f);
    // Shadow rays leave on the side the camera ray came from: a light behind the surface's
    // geometric plane cannot light this side, whatever the shading normal says.
    const glm::vec3 shadowOrigin = Path::shadows ? offsetRayOrigin(hit.point, hit.geometricNormal, scene_.scale()) : hit.point;
    for (const PointLight& light : effects_.lights) {
        const glm::vec3 toLight = light.position - hit.point;
        const float distanceSquared = glm::dot(toLight, toLight);
        if (!(distanceSquared > 0.0f)) {
            continue;
        }
        const glm::vec3 l = toLight / std::sqrt(distanceSquared);
        const float cosine = glm::dot(hit.shadingNormal, l);
        if (glm::dot(hit.geometricNormal, l) <= 0.0f || cosine <= 0.0f) {
            continue;
        }
        if constexpr (Path::shadows) {
            const glm::vec3 shadowSpan = light.position - shadowOrigin;
            const float shadowLength = glm::length(shadowSpan);
            ++rays.shadow;
            if (scene_.occluded({shadowOrigin, shadowSpan / shadowLength}, shadowLength)) {
                continue;
            }
        }
        // Without falloff (a preview) the light gives every surface facing it the irradiance it
        // gives one at unit distance.
        const glm::vec3 irradiance =
            effects_.on(Effect::lightFalloff) ? light.irradianceAt(distanceSquared) : light.color * light.intensity;
        diffuse += albedo * (cosine * irradiance);
        const glm::vec3 halfway = glm::normalize(l - ray.direction);
        const float highlight = std::max(0.0f, glm::dot(hit.shadingNormal, halfway));
        specular += material.specular * (std::pow(highlight, material.shininess) * irradiance);
    }
    return diffuse;
}

template <class Path>
glm::vec3 Renderer::shade(const Ray& ray, const SurfaceHit& hit, int depth, RayCounters& rays) const {
    const Material& material = scene_.material(hit.materialIndex);
    // Without the texture effect a textured material shows its `diffuse` color.
    const glm::vec3 albedo = Path::texture ? material.albedo(hit.uv) : material.diffuse;
    const float localWeight = 1.0f - material.reflectivity - material.transparency;

    glm::vec3 specular(0.0f);
    glm::vec3 color = settings_.ambient * material.ambient * albedo;
    color += directLighting<Path>(ray, hit, material, albedo, specular, rays);
    color = localWeight * color + specular + material.emission;
    if constexpr (Path::reflection || Path::refraction) {
        if (depth < settings_.maxDepth) {
            addMirrorAndGlass<Path>(ray, hit, material, depth, color, rays);
        }
    }
    return color;
}

template <class Path>
void Renderer::addMirrorAndGlass(const Ray& ray, const SurfaceHit& hit, const Material& material, int depth,
                                 glm::vec3& color, RayCounters& rays) const {
    const glm::vec3& n = hit.shadingNormal;
    const glm::vec3& ng = hit.geometricNormal;
    const auto mirrorDirection = [&] {
        const glm::vec3 mirrored = reflect(ray.direction, n);
        // A shading normal can tilt the mirror direction below the geometric surface; fall back to
        // the geometric normal there rather than send a ray into the surface.
        return glm::dot(mirrored, ng) > 0.0f ? mirrored : reflect(ray.direction, ng);
    };
    const auto traceReflection = [&](float weight) {
        const glm::vec3 direction = mirrorDirection();
        ++rays.reflection;
        return weight * trace<Path>({offsetRayOriginToward(hit.point, ng, direction, scene_.scale()), direction}, depth + 1, rays);
    };

    if constexpr (Path::reflection) {
        if (material.reflectivity > 0.0f) {
            color += traceReflection(material.reflectivity);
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
                color += traceReflection(material.transparency * reflectance);
            }
        }
        if constexpr (Path::refraction) {
            glm::vec3 refracted;
            if (reflectance < 1.0f && refract(ray.direction, n, eta, refracted)) {
                ++rays.refraction;
                color += material.transparency * (1.0f - reflectance) *
                         trace<Path>({offsetRayOriginToward(hit.point, ng, refracted, scene_.scale()), refracted}, depth + 1, rays);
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
