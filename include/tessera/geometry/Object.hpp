#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/core/Ray.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/RayPacket.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <string>

namespace tessera {

// What a primitive reports about its closest hit, in its own local space.
struct LocalHit {
    float t = 0.0f;
    glm::vec3 point{0.0f};
    glm::vec3 geometricNormal{0.0f};  // outward (the side the surface calls its front); any length
    glm::vec3 shadingNormal{0.0f};    // outward; any length
    glm::vec2 uv{0.0f};
    // The surface's partial derivatives dp/du and dp/dv at the hit (scene units per unit of uv), for
    // tangent frames and bump maps; either may be zero where the uv map is singular (a pole, an apex,
    // a mesh without uvs).
    glm::vec3 dpdu{0.0f};
    glm::vec3 dpdv{0.0f};
    int materialIndex = -1;           // -1: the object's own material
};

// A hit in world space, as the shading code sees it.
struct SurfaceHit {
    float t = 0.0f;                   // distance along the world ray (unit direction)
    glm::vec3 point{0.0f};
    glm::vec3 geometricNormal{0.0f};  // unit, on the side the ray came from
    glm::vec3 shadingNormal{0.0f};    // unit, on the same side as geometricNormal
    glm::vec2 uv{0.0f};
    glm::vec3 dpdu{0.0f};             // world-space dp/du and dp/dv (LocalHit), not flipped
    glm::vec3 dpdv{0.0f};
    bool frontFace = true;            // the ray arrived on the surface's outward side (entering)
    int materialIndex = 0;

    // The one place that decides front and back face: flips both normals to face the incoming ray.
    // Contract: both normals have unit length and point outward.
    void setFaceNormals(const glm::vec3& rayDirection, const glm::vec3& outwardGeometric,
                        const glm::vec3& outwardShading);
};

// Something a ray can hit. Each shape implements its intersection in local space; the base class
// carries rays and results between world and local space through the object's transform.
class Object {
public:
    virtual ~Object() = default;

    // Closest hit with 0 < t < tMax along a world ray; on success fills `hit` and returns true.
    bool intersect(const Ray& worldRay, float tMax, SurfaceHit& hit) const;
    // Whether anything blocks the world ray for 0 < t < tMax (any hit, for shadow rays).
    bool occluded(const Ray& worldRay, float tMax) const;
    // The same for each active ray of a packet of world rays (lane i limited by tMax[i]): the mask
    // of the rays that hit, with hits[i] for each, or that are blocked. Each lane gets exactly what
    // intersect() or occluded() gives its ray alone.
    RayPacket::Mask intersect(const RayPacket& worldRays, SurfaceHit* hits) const;
    RayPacket::Mask occluded(const RayPacket& worldRays) const;
    AABB worldBounds() const;

    virtual const char* typeName() const = 0;
    virtual std::size_t triangleCount() const { return 0; }

    int materialIndex() const { return materialIndex_; }
    void setMaterialIndex(int index) { materialIndex_ = index; }
    const Transform& transform() const { return transform_; }
    void setTransform(const Transform& transform) { transform_ = transform; }

protected:
    // Closest hit with 0 < t < tMax along a local-space ray (direction of any length).
    virtual bool intersectLocal(const Ray& localRay, float tMax, LocalHit& hit) const = 0;
    // Any hit; shapes with a cheaper test than the closest hit override it.
    virtual bool occludedLocal(const Ray& localRay, float tMax) const;
    // The packet forms; shapes whose rays gain from walking together (meshes) override them, the
    // others are tested lane by lane.
    virtual RayPacket::Mask intersectLocalPacket(const RayPacket& localRays, LocalHit* hits) const;
    virtual RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const;
    virtual AABB localBounds() const = 0;

private:
    // The world-space hit of `worldRay` from the local one.
    void toSurfaceHit(const Ray& worldRay, const LocalHit& local, SurfaceHit& hit) const;
    RayPacket toLocal(const RayPacket& worldRays) const;

    Transform transform_;
    int materialIndex_ = 0;
};

}  // namespace tessera
