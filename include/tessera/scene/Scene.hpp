#pragma once

#include "tessera/appearance/AreaLight.hpp"
#include "tessera/appearance/Light.hpp"
#include "tessera/appearance/Material.hpp"
#include "tessera/core/AABB.hpp"
#include "tessera/core/Isa.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/RayPacket.hpp"
#include "tessera/geometry/WideTree.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tessera {

// What is in the world: objects, the materials they refer to by index, and the lights.
class Scene {
public:
    int addMaterial(Material material);  // returns its index
    int findMaterial(const std::string& name) const;  // -1 when absent
    void addObject(std::unique_ptr<Object> object);
    void addLight(const PointLight& light) { lights_.push_back(light); }
    // Moves object `index` (file order) to a new placement, for animation; the top-level tree is out
    // of date until the next build(), which is all a moved object needs (its own tree, if it has one,
    // is in its local space). Contract: index < objects().size().
    void setObjectTransform(std::size_t index, const Transform& transform);
    // Replaces light `index`; contract: index < lights().size().
    void setLight(std::size_t index, const PointLight& light) { lights_[index] = light; }

    // Builds the top-level tree over the bounded objects (spheres, cones, meshes) from their world
    // boxes; unbounded objects (planes) are tested on their own. Call after the last addObject; until
    // then intersect() and occluded() test every object in turn.
    // The walk over the objects uses the wide tree of `isa`'s ray kernel (geometry/WideKernel.hpp).
    // It also gathers the area lights: the triangles and spheres whose material has emission, in
    // their current placement.
    void build(Isa isa = bestIsa());

    // Closest hit with 0 < t < tMax; fills `hit` on success. Of objects hit at exactly the same t
    // the one first in objects() (the scene file's order) wins, whatever order a walk meets them in.
    bool intersect(const Ray& ray, float tMax, SurfaceHit& hit) const;
    // Whether any object blocks the ray for 0 < t < tMax.
    bool occluded(const Ray& ray, float tMax) const;
    // The same for each active ray of a packet (geometry/RayPacket.hpp: a tile's primary rays for
    // one sample index, or their shadow rays toward one light), which walks the scene's tree and the
    // meshes' trees together: the mask of rays that hit, with hits[i] for each (hits has rays.size
    // entries), or that are blocked. Each lane gets what intersect() or occluded() gives its ray
    // alone: the same primitive at the same t, ties between objects included (the same rule).
    RayPacket::Mask intersect(const RayPacket& rays, SurfaceHit* hits) const;
    RayPacket::Mask occluded(const RayPacket& rays) const;

    // intersect() in its two steps, as the walks take them (geometry/HitRecord.hpp): the closest
    // hit found, as a record of its t, object (record.object: its index in objects()), primitive and
    // test parameters, which is all that Embree's rtcIntersect1 returns; and the SurfaceHit
    // described from it, once per ray. intersect() is closestHit() then describe(), bit for bit;
    // on a miss closestHit() leaves the record as it was.
    // The Scene decides what a description makes: everything, except that where no material the
    // hit object's surface may have (its own, or those its primitives name: a mesh's triangles,
    // Object::primitiveMaterials) has a texture or a map (nothing reads them) its uv, dpdu and dpdv
    // may be zero (Object's Uv::skippable: a sphere's, a cone's and a mesh's are). The renderer's
    // AOVs read the uv only through the texture. An object with a material index the scene does
    // not hold (scenes of shapes alone, in tests) is described whole.
    bool closestHit(const Ray& ray, float tMax, HitRecord& record) const;
    void describe(const Ray& ray, const HitRecord& record, SurfaceHit& hit) const;
    // The same for a packet: records[i] for each lane i of the mask returned (records has rays.size
    // entries), each what closestHit() gives its ray alone; describe() fills hits[i] for the lanes
    // of `lanes`.
    RayPacket::Mask closestHits(const RayPacket& rays, HitRecord* records) const;
    void describe(const RayPacket& rays, RayPacket::Mask lanes, const HitRecord* records, SurfaceHit* hits) const;

    const std::vector<std::unique_ptr<Object>>& objects() const { return objects_; }
    const std::vector<Material>& materials() const { return materials_; }
    const Material& material(int index) const { return materials_[static_cast<std::size_t>(index)]; }
    // For loaders that finish a material after the objects are read (its texture maps).
    Material& editMaterial(int index) { return materials_[static_cast<std::size_t>(index)]; }
    // One flag per material: whether some object uses it (a mesh, through any of its triangles).
    std::vector<bool> materialsInUse() const;
    const std::vector<PointLight>& lights() const { return lights_; }
    // The emitting triangles and spheres, gathered by build().
    const AreaLights& areaLights() const { return areaLights_; }
    // Objects whose material has emission but that no light sampling covers (planes, cones, and
    // spheres whose transform stretches them): they glow where seen and light nothing. Set by build().
    std::size_t unsampledEmitters() const { return unsampledEmitters_; }
    std::size_t triangleCount() const;
    AABB boundedObjectsBounds() const;  // the union of every bounded object's box (planes excluded)
    // The size of the scene's geometry, for offsets that must scale with it: the longest side of
    // boundedObjectsBounds(), or 1 for a scene of planes only. Set by build().
    float scale() const { return scale_; }

private:
    void walkObjects(const Ray& ray, float& tMax, bool (*visitLeaf)(void*, std::uint32_t, std::uint32_t, float&),
                     void* context) const;
    void walkObjects(const RayPacket& rays,
                     RayPacket::Mask (*visitLeaf)(void*, std::uint32_t, std::uint32_t, RayPacket::Mask, float*),
                     void* context) const;

    std::vector<std::unique_ptr<Object>> objects_;
    AABBoxTree topLevel_;                    // over boundedObjects_
    // The walk's trees, collapsed from topLevel_ (one object per leaf; the one of isa_ is filled).
    Isa isa_ = Isa::sse2;
    WideTree<4> topNarrow_;
    WideTree<8> topWide_;
    // An object as the walks meet it, with its index in objects_, which decides ties (closestHit()).
    struct Placed {
        const Object* object;
        std::uint32_t index;
    };
    std::vector<Placed> boundedObjects_;    // in tree order
    std::vector<Placed> unboundedObjects_;  // in file order
    bool built_ = false;
    float scale_ = 1.0f;
    std::vector<Material> materials_;
    std::vector<PointLight> lights_;
    AreaLights areaLights_;
    std::size_t unsampledEmitters_ = 0;

    void gatherAreaLights();
    // Uv::skippable where nothing reads the object's uv (its materials' textures and maps), as
    // describe() says.
    Uv uvOf(const Object& object) const;
};

}  // namespace tessera
