#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/core/Ray.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/HitRecord.hpp"
#include "tessera/geometry/RayPacket.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <string>
#include <utility>
#include <vector>

namespace tessera {

// What a primitive reports about its closest hit, in its own local space. Plain data, not zeroed:
// a shape's describeLocal writes every field (a description per hit, and a packet's up to 64, would
// otherwise fill it twice).
struct LocalHit {
    float t;
    glm::vec3 point;
    glm::vec3 geometricNormal;  // outward (the side the surface calls its front); any length
    glm::vec3 shadingNormal;    // outward; any length
    bool oneNormal;             // shadingNormal is geometricNormal (the same bits): mapped to world space once
    glm::vec2 uv;
    // The surface's partial derivatives dp/du and dp/dv at the hit (scene units per unit of uv), for
    // tangent frames and bump maps; either may be zero where the uv map is singular (a pole, an apex,
    // a mesh without uvs).
    glm::vec3 dpdu;
    glm::vec3 dpdv;
    int materialIndex;          // -1: the object's own material
};

// Whether a description makes the uv and dp/du, dp/dv (Uv::described) or may leave them zero
// (Uv::skippable): only a material's texture and maps read them (Scene::describe decides, from the
// object's material), and a sphere's and a cone's cost an atan2 (and an acos) a hit.
enum class Uv { described, skippable };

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

// Something a ray can hit. Each shape implements its intersection in local space in two steps, as
// the walks use them: finding the closest hit (a HitRecord) and describing a found one (a LocalHit);
// the base class carries rays and results between world and local space through the object's
// transform.
class Object {
public:
    virtual ~Object() = default;

    // Closest hit with 0 < t < tMax along a world ray; on success fills `hit` and returns true
    // (closestHit, then describe).
    bool intersect(const Ray& worldRay, float tMax, SurfaceHit& hit) const;
    // The same hit, found and not described: on success fills `record` (all but record.object, which
    // is the scene's) and returns true; otherwise leaves it as it was.
    bool closestHit(const Ray& worldRay, float tMax, HitRecord& record) const;
    // The SurfaceHit of a record that closestHit (or closestHits) gave for worldRay: exactly what
    // intersect() gives that ray. Contract: the record is this object's, for this ray. With
    // Uv::skippable, dpdu and dpdv are zero and a shape may leave uv zero (the sphere, the cone and
    // the mesh do); every other field is the same.
    void describe(const Ray& worldRay, const HitRecord& record, SurfaceHit& hit, Uv uv = Uv::described) const;
    // The same for the lanes of a packet that hit this object: hits[i] from records[i] for
    // worldRays.ray[i], each lane of `lanes` exactly what describe() gives it alone, in one call (the
    // shape's own loop, no virtual call a lane). Contract: each of those records is this object's.
    void describe(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, SurfaceHit* hits,
                  Uv uv = Uv::described) const {
        describeLocalPacket(worldRays, lanes, records, uv, hits);
    }
    // Whether anything blocks the world ray for 0 < t < tMax (any hit, for shadow rays).
    bool occluded(const Ray& worldRay, float tMax) const;
    // The same for each active ray of a packet of world rays (lane i limited by tMax[i]): the mask
    // of the rays that hit, with records[i] for each (each described by describe() of its lane's
    // ray), or that are blocked; the other lanes' records are left as they were. Each lane gets
    // exactly what closestHit() or occluded() gives its ray alone.
    RayPacket::Mask closestHits(const RayPacket& worldRays, HitRecord* records) const;
    RayPacket::Mask occluded(const RayPacket& worldRays) const;
    AABB worldBounds() const;

    virtual const char* typeName() const = 0;
    virtual std::size_t triangleCount() const { return 0; }
    // The scene materials that the shape's primitives name themselves (a mesh's triangles: its
    // LocalHit::materialIndex), each once, ascending; empty where every hit takes the object's own
    // material (materialIndex()). What Scene reads to decide whether a hit's uv is read (Uv).
    const std::vector<int>& primitiveMaterials() const { return primitiveMaterials_; }

    int materialIndex() const { return materialIndex_; }
    void setMaterialIndex(int index) { materialIndex_ = index; }
    const Transform& transform() const { return transform_; }
    void setTransform(const Transform& transform) { transform_ = transform; }

protected:
    // Closest hit with 0 < t < tMax along a local-space ray (direction of any length): on success
    // writes what describeLocal reads of `record` (its t always) and returns true; otherwise
    // leaves `record` as it was.
    virtual bool findLocal(const Ray& localRay, float tMax, HitRecord& record) const = 0;
    // The local hit of a record findLocal gave for worldRay's local ray. Shapes whose description
    // needs the ray make it with localRay(worldRay) (a mesh's needs none, and so skips the map).
    // With Uv::skippable it may write zero uv, dpdu and dpdv instead of computing them.
    virtual void describeLocal(const Ray& worldRay, const HitRecord& record, Uv uv, LocalHit& hit) const = 0;
    // describe() of a packet's lanes: describeLocal lane by lane, then the world map (describeLanes);
    // the final shapes override it through LaneByLaneShape (describeLanes over their own
    // describeLocal, called directly).
    virtual void describeLocalPacket(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records,
                                     Uv uv, SurfaceHit* hits) const;
    // Any hit; shapes with a cheaper test than the closest hit override it.
    virtual bool occludedLocal(const Ray& localRay, float tMax) const;
    // The packet forms; shapes whose rays gain from walking together (meshes) override them, the
    // others are tested lane by lane (LaneByLaneShape's overrides: without a virtual call a lane).
    virtual RayPacket::Mask findLocalPacket(const RayPacket& localRays, HitRecord* records) const;
    virtual RayPacket::Mask occludedLocalPacket(const RayPacket& localRays) const;
    virtual AABB localBounds() const = 0;

    // The loop of describeLocalPacket: for each lane i of `lanes`, describeLocal(worldRays.ray[i],
    // records[i], local) (describeLocal binds the same Uv choice), and then the world map into
    // hits[i]: toSurfaceHit lane by lane for the identity, and for any other transform all the lanes'
    // local hits at once (toSurfaceHits), with the same bits.
    template <class DescribeLocal>
    void describeLanes(const RayPacket& worldRays, RayPacket::Mask lanes, const HitRecord* records, Uv uv,
                       SurfaceHit* hits, DescribeLocal&& describeLocal) const {
        if (transform_.isIdentity()) {
            for (RayPacket::Mask m = lanes; m != 0; m &= m - 1) {
                const int i = __builtin_ctzll(m);
                LocalHit local;
                describeLocal(worldRays.ray[i], records[i], local);
                toSurfaceHit(worldRays.ray[i], local, uv, hits[i]);
            }
            return;
        }
        LocalHit local[RayPacket::capacity];
        int lane[RayPacket::capacity];
        int count = 0;
        for (RayPacket::Mask m = lanes; m != 0; m &= m - 1, ++count) {
            lane[count] = __builtin_ctzll(m);
            describeLocal(worldRays.ray[lane[count]], records[lane[count]], local[count]);
        }
        toSurfaceHits(worldRays, lane, local, count, uv, hits);
    }
    // Set once by a shape whose primitives name their materials (primitiveMaterials()).
    void setPrimitiveMaterials(std::vector<int> materials) { primitiveMaterials_ = std::move(materials); }

    // The local ray the queries test for worldRay, bit for bit.
    Ray localRay(const Ray& worldRay) const { return transform_.isIdentity() ? worldRay : transform_.toLocal(worldRay); }

private:
    // The world-space hit of `worldRay` from the local one. With Uv::skippable, dp/du and dp/dv are
    // zero without being mapped (nothing reads them; the shape may have left them zero).
    void toSurfaceHit(const Ray& worldRay, const LocalHit& local, Uv uv, SurfaceHit& hit) const;
    // The same for `count` lanes of a packet: local[k] of worldRays.ray[lane[k]] into hits[lane[k]],
    // each exactly what toSurfaceHit gives it, with the maps done across lanes (Transform's
    // pointsToWorld and the others). Contract: the transform is not the identity.
    void toSurfaceHits(const RayPacket& worldRays, const int* lane, const LocalHit* local, int count, Uv uv,
                       SurfaceHit* hits) const;
    RayPacket toLocal(const RayPacket& worldRays) const;

    Transform transform_;
    int materialIndex_ = 0;
    std::vector<int> primitiveMaterials_;
};

}  // namespace tessera
