#pragma once

#include <cstdint>

namespace tessera {

// What a closest-hit query finds (Object::closestHit, Scene::closestHit): the hit's distance, its
// object and primitive and the parameters of its test, enough for Object::describe to make the
// SurfaceHit later with exactly the bits describing it at once would give. The walks keep one of
// these per ray and describe only the final one, as pbrt-v4's shapes return a TriangleIntersection
// {b0, b1, b2, t} that becomes a SurfaceInteraction once, and Embree's rtcIntersect1 returns an
// RTCHit that the application interpolates.
// Plain data, not zeroed (a packet query keeps 64): a query writes the fields its shape's describe
// reads, and only where it reports a hit.
struct HitRecord {
    float t;                  // along the ray asked about (world and local: transforms keep t)
    std::uint32_t object;     // Scene: the object's index in Scene::objects()
    std::uint32_t primitive;  // TriangleSoup: the triangle (tree order); Cone: 1 on the base, 0 on the side
    std::uint32_t corner;     // TriangleSoup: where its corners lie and their row stride (BlockHit)
    std::uint32_t stride;
    float b1;                 // TriangleSoup: the barycentrics of corners 1 and 2
    float b2;
    double root;              // Sphere: the root in double, which t rounds
};

}  // namespace tessera
