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
#include <memory>
#include <optional>
#include <string>
#include <vector>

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
// with supersampling, a uniform jittered grid or adaptive (PixelSampler). With uniform sampling the
// camera rays of each 8 x 8 block of pixels are traced as one packet per sample index, their
// shadow rays toward each point light as one packet (geometry/RayPacket.hpp), and the reflection
// and refraction rays of their hits, bounce by bounce, as packets too, with theirs; every sample is
// bit for bit what radiance() gives its camera ray alone (Scene::intersect of a packet gives each
// ray its single-ray hit, ties between objects included).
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

    // A request on `cancel` stops the render within one block of pixels per thread (one row of
    // their sample grids); the result then says
    // `cancelled` and its image must not be used (the pixels of tiles not rendered are unset).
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
    // What render() gives an adaptive camera sample at image position `position`, on any round:
    // its ray traced alone with the ray cone of max_spp's samples, which render() gives every adaptive
    // sample (with uniform sampling, the one grid's cone, as radiance() of that camera ray).
    glm::vec3 adaptiveSampleRadiance(const glm::vec2& position, RayCounters& rays) const;

    int tileCount() const;
    // The uniform grid's samples per pixel, or adaptive sampling's first round; 1 without anti-aliasing.
    int samplesPerPixel() const { return sampler_.fewestSamples(); }
    const PixelSampler& sampler() const { return sampler_; }
    const Camera& camera() const { return camera_; }
    const EffectSet& effects() const { return effects_; }
    const RenderSettings& settings() const { return settings_; }
    // The most that one render thread's packet workspace (PacketWork) holds in a render of
    // `maxDepth` bounces: a PacketLevel for each depth from 0 to maxDepth (RenderMemory counts it).
    static double packetWorkBytes(int maxDepth);

private:
    // What renderPath writes into a pixel: its radiance, or the number of samples it took.
    enum class PixelValue { radiance, sampleCount };
    // `Path` is a ShadingPath (Renderer.cpp): the effects compiled in, as constants.
    template <class Path>
    void renderPath(int firstTile, int tileCount, PixelValue value, RenderResult& result, RenderProgress* progress,
                    const CancelFlag* cancel) const;
    // A hit while it is shaded: its material, its maps applied, and the light gathered so far.
    struct ShadingPoint {
        const Material* material = nullptr;
        SurfaceHit hit;  // the shading normal as the normal and bump maps tilt it
        SurfaceLook look;
        glm::vec3 shadowOrigin{0.0f};  // where shadow rays leave
        glm::vec3 diffuse{0.0f};
        glm::vec3 specular{0.0f};
    };
    // The direction from a hit toward a point light that can light the side the ray came from.
    struct LightDirection {
        glm::vec3 unit{0.0f};
        float cosine = 0.0f;  // with the shading normal
        float distanceSquared = 0.0f;
    };

    // A reflection or refraction ray that a hit sends, and how its radiance is weighted into the
    // hit's color: filter * (weight * radiance) for a refracted ray (the material's transmission
    // filter), weight * radiance for a reflected one.
    struct SecondaryRay {
        Ray ray;
        RayCone cone;
        float weight = 0.0f;
        const glm::vec3* filter = nullptr;  // refraction only
        glm::vec3 weighted(const glm::vec3& radiance) const {
            return filter != nullptr ? *filter * (weight * radiance) : weight * radiance;
        }
    };
    // The secondary rays a hit can send, in the order their terms are added to its color: the
    // mirror reflection, the Fresnel reflection of a transparent material, the refraction.
    static constexpr int secondarySlots = 3;

    // One depth of a packet's tree of rays (Wald, Slusallek, Benthin, Wagner 2001 trace a packet's
    // next bounce as the next packet): its rays, each lane with its own ray cone, their hits and
    // shading, and the secondary rays each lane sends, in slots, with the radiance they bring back.
    struct PacketLevel {
        RayPacket rays;
        RayCone cones[RayPacket::capacity];
        SurfaceHit hits[RayPacket::capacity];
        ShadingPoint points[RayPacket::capacity];
        glm::vec3 colors[RayPacket::capacity];  // each lane's radiance, once the level is traced
        // Where lane i's ray came from: lane fromLane[i] of the level above sent it as *from[i].
        const SecondaryRay* from[RayPacket::capacity];
        int fromLane[RayPacket::capacity];
        // The rays lane i's ray cost, once the level is traced: itself, its shadow rays toward point
        // and area lights, and the rays it sent with theirs, level by level (not the continuations
        // past cut-outs, which the packet's hit test counts for the packet). Set to 1 where the ray
        // is put into the level's packet, each shadow ray counted where it is put into its packet.
        std::uint32_t laneRays[RayPacket::capacity];
        // The secondary rays the lanes send, slot by slot in lane order, as the next level's packets
        // take them: secondary[slot][j] for j < sentCount[slot], sent by lane secondaryLane[slot][j].
        int sentCount[secondarySlots];
        SecondaryRay secondary[secondarySlots][RayPacket::capacity];
        int secondaryLane[secondarySlots][RayPacket::capacity];
        // The shadow rays toward one point light, from lanes shadowLane[k] in direction toward[k].
        RayPacket shadows;
        int shadowLane[RayPacket::capacity];
        LightDirection toward[RayPacket::capacity];
    };
    // The workspace of one thread's packets for a whole render: a PacketLevel per depth, made as the
    // rays first reach it and reused for every packet after, so that no packet allocates (a level is
    // tens of kilobytes, and the depth limit can be 64: too much for the stack once per recursion).
    class PacketWork {
    public:
        PacketLevel& level(int depth);

    private:
        std::vector<std::unique_ptr<PacketLevel>> levels_;
    };

    // `cone` is the ray's (RayCone), for the footprints of its texture lookups.
    template <class Path>
    glm::vec3 trace(const Ray& ray, const RayCone& cone, int depth, RayCounters& rays) const;
    // The radiance of the camera rays through image positions [0, count) (count <= RayPacket's
    // capacity) into samples[0, count), every lane with the ray cone `cone`: the rays traced as one
    // packet by traceLevel. Each sample is what trace() gives its ray alone with `cone`, up to the
    // packet's exact ties between two objects (Scene::intersect). `sampleRays` (may be null): each
    // sample's rays into sampleRays[0, count), as PacketLevel::laneRays counts them.
    template <class Path>
    void tracePrimaryPacket(const glm::vec2* positions, int count, const RayCone& cone, PacketWork& work,
                            glm::vec3* samples, RayCounters& rays, std::uint32_t* sampleRays = nullptr) const;
    // The radiance of the rays of work.level(depth) (their rays and cones filled) into its colors:
    // the rays traced as one packet, the shadow rays of their hits toward each point light as one
    // packet per light, the reflection and refraction rays they send as the packets of the next
    // level, 64 at a time, and the radiance they bring back added to each lane as
    // addMirrorAndGlass adds it; area-light rays single. Each lane gets what trace() gives its ray
    // alone at `depth`, up to exact ties between two objects.
    template <class Path>
    void traceLevel(PacketWork& work, int depth, RayCounters& rays) const;
    // Traces the secondary rays that the lanes of work.level(depth) send, as packets of the next
    // level, and adds the radiance each brings back to its lane's color, each lane's terms in slot
    // order, as addMirrorAndGlass adds them.
    template <class Path>
    void traceSecondaryRays(PacketWork& work, int depth, RayCounters& rays) const;
    // The closest hit that a cut-out (opacity map) does not let the ray through, for 0 < t < tMax.
    template <class Path>
    bool intersectOpaque(const Ray& ray, const RayCone& cone, float tMax, SurfaceHit& hit, RayCounters& rays) const;
    // The same for each active lane of a packet, lane i with the ray cone cones[i] (no cones: the
    // cut-outs of shadow rays, looked up at a point): the mask of the lanes that found one, in
    // hits[lane].
    template <class Path>
    RayPacket::Mask intersectOpaque(const RayPacket& packet, const RayCone* cones, SurfaceHit* hits,
                                    RayCounters& rays) const;
    // `hit`, the closest hit of `ray` for 0 < t < tMax, or past each cut-out hit the next one, until
    // one is opaque (true, in `hit`) or the ray has left (false).
    bool continuePastCutouts(const Ray& ray, const RayCone& cone, float tMax, SurfaceHit& hit, RayCounters& rays) const;
    // Whether anything opaque blocks the ray for 0 < t < tMax.
    template <class Path>
    bool occludedOpaque(const Ray& ray, float tMax, RayCounters& rays) const;
    // The same for each active lane of a packet: the mask of the blocked lanes.
    template <class Path>
    RayPacket::Mask occludedOpaque(const RayPacket& packet, RayCounters& rays) const;
    // Whether the opacity map of the hit's material lets rays through at the hit.
    bool cutAway(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, RayCounters& rays) const;
    template <class Path>
    glm::vec3 shade(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, int depth, RayCounters& rays) const;
    // The hits of the lanes of `level` in `found`, shaded at `depth` as shade() shades them: their
    // local terms into level.colors (the other lanes get the background), their shadow rays toward
    // each point light as one packet, and the secondary rays they send into level.secondary.
    template <class Path>
    void shadeLevel(PacketLevel& level, RayPacket::Mask found, int depth, RayCounters& rays) const;
    // The first step of shade(): `point` set for the hit, the material's maps looked up at it,
    // written in place (a packet's lanes into their PacketLevel's points), not returned: copying a
    // returned ShadingPoint (164 bytes) was the costliest line of shadeLevel's own instructions.
    template <class Path>
    void beginShading(const Ray& ray, const RayCone& cone, const SurfaceHit& surface, ShadingPoint& point,
                      RayCounters& rays) const;
    // Whether `light` can light the hit's side the ray came from, and from which direction.
    static bool towardPointLight(const PointLight& light, const SurfaceHit& hit, LightDirection& toward);
    // Adds the diffuse light and the highlight of an unblocked point light to `point`.
    void addPointLight(const PointLight& light, const LightDirection& toward, const Ray& ray, ShadingPoint& point) const;
    // The last step of shade(), once every point light is added to `point`: localShading, then the
    // reflected and refracted rays.
    template <class Path>
    glm::vec3 finishShading(const Ray& ray, const RayCone& cone, const SurfaceHit& surface, ShadingPoint& point,
                            int depth, RayCounters& rays) const;
    // The hit's color before its reflected and refracted terms: the area lights, the ambient,
    // diffuse, highlight and emitted terms.
    template <class Path>
    glm::vec3 localShading(const Ray& ray, const SurfaceHit& surface, ShadingPoint& point, RayCounters& rays) const;
    // Adds the reflected and refracted terms of a hit at `depth` < max_depth to `color`, each
    // secondary ray traced alone.
    template <class Path>
    void addMirrorAndGlass(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, const Material& material,
                           int depth, glm::vec3& color, RayCounters& rays) const;
    // Calls send(slot, secondary) for each secondary ray the hit of `ray` sends, in slot order,
    // counting it in `rays`.
    template <class Path, class Send>
    void forEachSecondaryRay(const Ray& ray, const RayCone& cone, const SurfaceHit& hit, const Material& material,
                             RayCounters& rays, Send&& send) const;
    // The diffuse light the area lights give the hit, adding their highlights to `specular`;
    // shadow rays leave from `shadowOrigin`.
    template <class Path>
    glm::vec3 areaLighting(const Ray& ray, const SurfaceHit& hit, const SurfaceLook& look, const glm::vec3& shadowOrigin,
                           glm::vec3& specular, RayCounters& rays) const;
    // The material's values at the hit, its maps applied over a footprint `uvWidth` across (0: at a
    // point), into `look`, which holds the material's constants (the maps replace what they
    // cover); normal and bump maps change hit.shadingNormal.
    void lookUpMaps(const Material& material, SurfaceHit& hit, float uvWidth, SurfaceLook& look, RayCounters& rays) const;
    // The footprint of the ray's texture lookups at the hit (uvFootprint), or 0 without texture filtering.
    float lookupFootprint(const Ray& ray, const RayCone& cone, const SurfaceHit& hit) const;

    const Scene& scene_;
    RenderSettings settings_;
    Camera camera_;
    EffectSet effects_;
    PixelSampler sampler_;  // where each pixel's samples go
    int lightSamplesPerSide_;  // of the n x n grid of light samples per shading point
    MapSwitches maps_;    // which map kinds the effects let shading apply
    // By material index: whether the material has a map that lookUpMaps applies (any kind maps_
    // turns on but the opacity map, which cutAway reads), so that shading skips the lookups of the
    // others. The scene's materials are final once a Renderer is made of it. A byte a material (1:
    // it looks up), not std::vector<bool>, whose bit lookup cost 17 instructions a hit.
    std::vector<std::uint8_t> looksUpMaps_;
    RayCone sampleCone_;  // of each camera sample's ray
    // Adaptive sampling: the cone of every camera sample, on every round, that of max_spp's samples
    // (of the square grid nearest their count), the most a pixel may take, so that a pixel's
    // samples see texture detail down to that footprint, its mean converges to what uniform
    // max_spp gives, and detail its first samples disagree on is refined, not blurred away by the
    // first round's wider cone (which the stopping
    // rule cannot see, since it gives no disagreement: on scenes/textured.json at threshold 0.02 it
    // cost RMSE 0.0100 against 0.0081 under the 4x rounds, docs/bench/results.md at 89eb639).
    RayCone adaptiveCone_;
    bool filterTextures_;  // Effect::textureFiltering: lookups over each ray cone's footprint
};

// Maps an AOV image to [0, 1] for 8-bit formats: normals n -> n / 2 + 1/2; depth -> t / (largest
// finite t), misses white; spp -> count / (largest count). Albedo is left as it is (it is
// sRGB-encoded like a color).
void mapAovForDisplay(Aov aov, Image& image);

}  // namespace tessera
