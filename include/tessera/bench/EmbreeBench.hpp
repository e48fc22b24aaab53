#pragma once

#include "tessera/bench/Bench.hpp"

#include <string>

namespace tessera {

// `tessera bench embree`: the same rays as `bench rays`, traced by tessera and by Intel Embree 3
// over the same triangles, in one run: pixel-center primary rays with tessera's single-ray path,
// Embree's rtcIntersect1 (default and RTC_SCENE_FLAG_ROBUST scenes) and rtcIntersect16 on 4 x 4
// pixel packets, beside tessera's packets of 4 x 4 and 8 x 8 pixels; tessera's rays both ways:
// found alone (Scene::closestHit and its packet form: the hit record, t, object, triangle and
// barycentrics, which is what Embree's queries return) and found and described (Scene::intersect:
// the whole SurfaceHit a renderer shades); then one shadow ray per hit toward the first light with
// tessera's any-hit path and its packets, rtcOccluded1 and rtcOccluded16 (4 x 4 packets, missed
// pixels masked off). Both build times, every throughput, their ratios and the pixels whose hit
// differs (hit against miss, or distances apart by more than 1e-4 relative; for shadows, blocked
// against unblocked). Built only when Embree is found; the scene must hold meshes only.
struct EmbreeComparison {
    std::string scene;
    std::string cpu;
    std::string isa;  // tessera's ray kernel
    std::string embreeVersion;
    int threads = 0;
    int repeats = 0;
    std::size_t triangles = 0;
    std::size_t rays = 0;
    std::size_t shadowRays = 0;
    Measurement tesseraBuildSeconds;
    Measurement embreeBuildSeconds;
    Measurement tesseraMraysPerSecond;  // found and described (Scene::intersect), one ray at a time
    // Found alone (Scene::closestHit and its packet form: the hit record, what rtcIntersect1 and
    // rtcIntersect16 return, and so the figures to compare with Embree's).
    Measurement foundMraysPerSecond;
    Measurement foundPacket16MraysPerSecond;
    Measurement foundPacket64MraysPerSecond;
    Measurement embreeMraysPerSecond;        // rtcIntersect1
    Measurement embreeRobustMraysPerSecond;  // rtcIntersect1, robust scene
    Measurement embreePacketMraysPerSecond;  // rtcIntersect16
    Measurement tesseraPacket16MraysPerSecond;  // tessera's packets (Scene::intersect of a RayPacket), 4 x 4 pixels
    Measurement tesseraPacket64MraysPerSecond;  // 8 x 8 pixels
    Measurement tesseraShadowMraysPerSecond;
    Measurement tesseraShadowPacket16MraysPerSecond;  // Scene::occluded of a RayPacket
    Measurement tesseraShadowPacket64MraysPerSecond;
    Measurement embreeShadowMraysPerSecond;        // rtcOccluded1
    Measurement embreeShadowPacketMraysPerSecond;  // rtcOccluded16
    std::size_t differingPixels = 0;
    std::size_t differingShadows = 0;
    // Rays whose hit from tessera's packets (either size) is not its single-ray hit to the bit (t,
    // or hit against miss), and shadow rays whose blocked flag differs: 0 unless two objects tie.
    std::size_t packetMismatches = 0;
    // Rays whose record (single or packet) has not the t of their described single-ray hit, to the
    // bit (or hit against miss): 0 always, since intersect() is closestHit() then describe().
    std::size_t recordMismatches = 0;

    std::string toText() const;
};

// Whether this build has Embree (CMake found it). Without it `tessera bench embree` is not offered,
// and compareWithEmbree throws.
bool embreeIsBuiltIn();

EmbreeComparison compareWithEmbree(const std::string& scenePath, int threads, int repeats, const LoadOptions& options);

}  // namespace tessera
