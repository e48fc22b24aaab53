#include "tessera/scene/Scene.hpp"

#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/geometry/WideKernel.hpp"

#include <glm/gtx/component_wise.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

namespace tessera {

namespace {

bool emits(const Material& material) {
    return glm::compMax(material.emission) > 0.0f;
}

// Whether a transform keeps spheres round (rotation, uniform scale, translation), so that a
// sphere's world form is a sphere of radius * scale. The columns of its linear part are then
// orthogonal and of one length; 1e-4 of the squared length allows for the rounding of a rotation
// built from degrees, far below a stretch anyone could see.
bool keepsSpheresRound(const Transform& transform, float& scale) {
    const glm::mat3 linear(transform.worldFromLocal());
    const float squared = (glm::dot(linear[0], linear[0]) + glm::dot(linear[1], linear[1]) +
                           glm::dot(linear[2], linear[2])) / 3.0f;
    const float tolerance = 1e-4f * squared;
    for (int i = 0; i < 3; ++i) {
        if (std::fabs(glm::dot(linear[i], linear[i]) - squared) > tolerance ||
            std::fabs(glm::dot(linear[i], linear[(i + 1) % 3])) > tolerance) {
            return false;
        }
    }
    scale = std::sqrt(squared);
    return squared > 0.0f;
}

// The tie rule of Scene::intersect: of objects hit at exactly the same t, the one of lower index in
// the scene's objects wins, in any walk. Every object test keeps its strict t < limit; an object is
// tested against the ray's best hit so far (at bestT, by object bestIndex) with the limit this
// returns: bestT for a later object, so that only a nearer hit wins, and for an earlier one the
// least float above bestT, std::nextafter(bestT, +inf). No float lies between the two, so t < that
// limit is exactly t <= bestT: a hit at bestT itself wins, and nothing farther. bestT is below the
// caller's tMax (strict), so the limit is at most tMax and admits nothing the caller excluded.
// Where it raises the limit, bestT is a hit's distance, 0 < bestT < inf, and std::nextafter is
// then the increment of its bits (positive IEEE 754 floats are ordered as their bit patterns;
// FLT_MAX steps to +inf), which the packet walk's loop over all its lanes takes without a branch.
float tieLimit(float bestT, std::uint32_t index, std::uint32_t bestIndex) {
    std::uint32_t bits;
    std::memcpy(&bits, &bestT, sizeof bits);
    bits += index < bestIndex ? 1u : 0u;
    std::memcpy(&bestT, &bits, sizeof bits);
    return bestT;
}

// Whether anything reads the uv, dp/du and dp/dv of a hit on a surface of this material: its texture
// and each of its maps (the renderer looks them up by uv, with footprints from dp/du and dp/dv
// (RayCone), and builds normal and bump maps' tangent frames from dp/du and dp/dv; the albedo AOV
// reads the texture). The materials are read as they are at each description, so a texture loaded
// after build() counts.
bool readsUv(const Material& material) {
    static_assert(mapSlotCount == 8, "a new map reads the uv: add it here");
    return material.texture || material.ambientOcclusionMap || material.specularMap || material.shininessMap ||
           material.roughnessMap || material.normalMap || material.bumpMap || material.opacityMap;
}

// Whether any of a mesh's materials (Object::primitiveMaterials; a negative one: the object's own,
// `objectMaterial`) reads the uv, or is not one of `materials` (then described whole): the meshes'
// case of Scene::uvOf.
bool anyReadsUv(const std::vector<Material>& materials, const std::vector<int>& own, int objectMaterial) {
    return std::any_of(own.begin(), own.end(), [&](int material) {
        const auto index = static_cast<std::size_t>(material >= 0 ? material : objectMaterial);
        return index >= materials.size() || readsUv(materials[index]);
    });
}

}  // namespace

int Scene::addMaterial(Material material) {
    materials_.push_back(std::move(material));
    return static_cast<int>(materials_.size()) - 1;
}

int Scene::findMaterial(const std::string& name) const {
    for (std::size_t i = 0; i < materials_.size(); ++i) {
        if (materials_[i].name == name) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

void Scene::addObject(std::unique_ptr<Object> object) {
    objects_.push_back(std::move(object));
    built_ = false;
}

void Scene::setObjectTransform(std::size_t index, const Transform& transform) {
    objects_[index]->setTransform(transform);
    built_ = false;
}

void Scene::build(Isa isa) {
    boundedObjects_.clear();
    unboundedObjects_.clear();
    std::vector<Placed> bounded;
    std::vector<AABB> boxes;
    for (std::size_t i = 0; i < objects_.size(); ++i) {
        const Placed placed{objects_[i].get(), static_cast<std::uint32_t>(i)};
        const AABB box = placed.object->worldBounds();
        if (box.bounded()) {
            bounded.push_back(placed);
            boxes.push_back(box);
        } else {
            unboundedObjects_.push_back(placed);
        }
    }
    // One object per leaf: an object test costs far more than a box test.
    topLevel_.build(boxes, 1, AABBoxTree::Builder::sah);
    for (std::uint32_t index : topLevel_.takePrimitiveOrder()) {
        boundedObjects_.push_back(bounded[index]);
    }
    isa_ = isa;
    const auto placeLeaf = [](std::uint32_t first, std::uint32_t) { return first; };
    topNarrow_ = WideTree<4>{};
    topWide_ = WideTree<8>{};
    if (treeWidth(isa_) == 8) {
        topWide_.build(topLevel_, 1, placeLeaf);
    } else {
        topNarrow_.build(topLevel_, 1, placeLeaf);
    }
    const AABB all = boundedObjectsBounds();
    const float longest = all.empty() ? 0.0f : glm::compMax(all.extent());
    scale_ = longest > 0.0f && std::isfinite(longest) ? longest : 1.0f;
    gatherAreaLights();
    built_ = true;
}

void Scene::gatherAreaLights() {
    areaLights_ = AreaLights{};
    unsampledEmitters_ = 0;
    for (const auto& object : objects_) {
        const Transform& toWorld = object->transform();
        if (const auto* soup = dynamic_cast<const TriangleSoup*>(object.get())) {
            // A mirroring transform turns the world winding against the front the normals keep.
            const bool mirrored = glm::determinant(glm::mat3(toWorld.worldFromLocal())) < 0.0f;
            for (std::size_t i = 0; i < soup->triangleCount(); ++i) {
                const Material& m = material(soup->triangleMaterial(i));
                if (!emits(m)) {
                    continue;
                }
                const Triangle triangle = soup->triangle(i);
                // A mesh's own normals decide which side of a triangle is its front, whatever the
                // winding (TriangleSoup), and so which side it emits on: taken at its centroid.
                const glm::vec3 normalSum = triangle.n[0] + triangle.n[1] + triangle.n[2];
                const bool reversed = (glm::dot(normalSum, triangle.geometricNormal()) < 0.0f) != mirrored;
                areaLights_.addTriangle(toWorld.pointToWorld(triangle.p[0]),
                                        toWorld.pointToWorld(triangle.p[reversed ? 2 : 1]),
                                        toWorld.pointToWorld(triangle.p[reversed ? 1 : 2]), m.emission);
            }
            continue;
        }
        const Material& m = material(object->materialIndex());
        if (!emits(m)) {
            continue;
        }
        const auto* sphere = dynamic_cast<const Sphere*>(object.get());
        float scale = 1.0f;
        if (sphere != nullptr && keepsSpheresRound(toWorld, scale)) {
            areaLights_.addSphere(toWorld.pointToWorld(sphere->center()), sphere->radius() * scale, m.emission);
        } else {
            ++unsampledEmitters_;
        }
    }
}

bool Scene::intersect(const Ray& ray, float tMax, SurfaceHit& hit) const {
    HitRecord record;
    if (!closestHit(ray, tMax, record)) {
        return false;
    }
    describe(ray, record, hit);
    return true;
}

Uv Scene::uvOf(const Object& object) const {
    const auto index = static_cast<std::size_t>(object.materialIndex());
    const std::vector<int>& own = object.primitiveMaterials();
    if (own.empty()) {
        return index < materials_.size() && !readsUv(materials_[index]) ? Uv::skippable : Uv::described;
    }
    return anyReadsUv(materials_, own, object.materialIndex()) ? Uv::described : Uv::skippable;
}

void Scene::describe(const Ray& ray, const HitRecord& record, SurfaceHit& hit) const {
    const Object& object = *objects_[record.object];
    object.describe(ray, record, hit, uvOf(object));
}

bool Scene::closestHit(const Ray& ray, float tMax, HitRecord& record) const {
    if (!built_) {
        // In the objects' order under strict limits: of equal t the first stays, as the tie rule says.
        bool found = false;
        for (std::size_t i = 0; i < objects_.size(); ++i) {
            if (objects_[i]->closestHit(ray, tMax, record)) {
                record.object = static_cast<std::uint32_t>(i);
                tMax = record.t;
                found = true;
            }
        }
        return found;
    }
    // The best hit so far: `record`, once found; tLimit is its t, or the caller's tMax until then.
    struct Closest {
        const Ray& ray;
        HitRecord& record;
        bool found;
        void test(const Placed& placed, float& tLimit) {
            if (placed.object->closestHit(ray, found ? tieLimit(record.t, placed.index, record.object) : tLimit, record)) {
                tLimit = record.t;
                found = true;
                record.object = placed.index;
            }
        }
    } closest{ray, record, false};
    for (const Placed& placed : unboundedObjects_) {
        closest.test(placed, tMax);
    }
    if (boundedObjects_.size() == 1) {
        // The top-level tree is then one leaf, whose box test only culls: the object's own test
        // decides (a mesh's starts with the same box), so the walk is skipped.
        closest.test(boundedObjects_.front(), tMax);
        return closest.found;
    }
    struct Walk {
        const Scene& scene;
        Closest& closest;
    } walk{*this, closest};
    walkObjects(ray, tMax, [](void* context, std::uint32_t first, std::uint32_t count, float& tLimit) {
        auto& w = *static_cast<Walk*>(context);
        for (std::uint32_t i = first; i < first + count; ++i) {
            w.closest.test(w.scene.boundedObjects_[i], tLimit);
        }
        return false;
    }, &walk);
    return closest.found;
}

void Scene::walkObjects(const Ray& ray, float& tMax, kernel::LeafVisitor visitLeaf, void* context) const {
    if (treeWidth(isa_) == 8) {
        kernel::traverse(isa_, topWide_, ray, tMax, visitLeaf, context);
    } else {
        kernel::traverse(isa_, topNarrow_, ray, tMax, visitLeaf, context);
    }
}

bool Scene::occluded(const Ray& ray, float tMax) const {
    if (!built_) {
        for (const auto& object : objects_) {
            if (object->occluded(ray, tMax)) {
                return true;
            }
        }
        return false;
    }
    for (const Placed& placed : unboundedObjects_) {
        if (placed.object->occluded(ray, tMax)) {
            return true;
        }
    }
    if (boundedObjects_.size() == 1) {
        return boundedObjects_.front().object->occluded(ray, tMax);  // as in intersect()
    }
    struct Any {
        const Scene& scene;
        const Ray& ray;
        float tMax;
        bool blocked;
    } any{*this, ray, tMax, false};
    float tLimit = tMax;
    walkObjects(ray, tLimit, [](void* context, std::uint32_t first, std::uint32_t count, float&) {
        auto& a = *static_cast<Any*>(context);
        for (std::uint32_t i = first; i < first + count; ++i) {
            if (a.scene.boundedObjects_[i].object->occluded(a.ray, a.tMax)) {
                a.blocked = true;
                return true;
            }
        }
        return false;
    }, &any);
    return any.blocked;
}

RayPacket::Mask Scene::intersect(const RayPacket& rays, SurfaceHit* hits) const {
    HitRecord records[RayPacket::capacity];
    const RayPacket::Mask found = closestHits(rays, records);
    describe(rays, found, records, hits);
    return found;
}

void Scene::describe(const RayPacket& rays, RayPacket::Mask lanes, const HitRecord* records, SurfaceHit* hits) const {
    // By object: the lanes of the lowest lane's object, described by that object in one call (its
    // shape's own loop, Object::describe), then the next object's among those left. A packet's hits
    // lie on few objects (a tile's rays on a mesh or two): the pass over the lanes per object costs
    // about what a virtual call a lane did (docs/performance.md, "Hits described by object"), and
    // the shape's loop calls its describeLocal directly.
    using Mask = RayPacket::Mask;
    while (lanes != 0) {
        const std::uint32_t object = records[__builtin_ctzll(lanes)].object;
        Mask same = 0;
        for (Mask m = lanes; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            same |= Mask{records[i].object == object} << i;
        }
        objects_[object]->describe(rays, same, records, hits, uvOf(*objects_[object]));
        lanes &= ~same;
    }
}

RayPacket::Mask Scene::closestHits(const RayPacket& rays, HitRecord* records) const {
    using Mask = RayPacket::Mask;
    Mask found = 0;
    if (!built_) {
        return rays.activeLanesWhere([&](int i) { return closestHit(rays.ray[i], rays.tMax[i], records[i]); });
    }
    // `live` carries each ray's limit down to the nearest hit so far, as tMax does in closestHit(),
    // with the tie rule's limits (tieLimit) for the rays that have a hit; it is the packet itself
    // until an object changes a limit or the mask (a packet whose rays miss every box copies nothing).
    // Lane i's best hit so far is records[i], where `found` has bit i, and bestIndex[i] its object
    // (records[i].object), or 0 without a hit, which no object precedes: tieLimit(t, index,
    // bestIndex[i]) is then lane i's limit for object `index`, with or without a hit.
    std::optional<RayPacket> live;
    std::uint32_t bestIndex[RayPacket::capacity] = {};
    const auto test = [&](const Placed& placed) {
        for (Mask m = found; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            live->tMax[i] = tieLimit(records[i].t, placed.index, records[i].object);
        }
        const Mask hit = placed.object->closestHits(live ? *live : rays, records);
        if (hit != 0 && !live) {
            live.emplace(rays);
        }
        found |= hit;
        for (Mask m = hit; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            records[i].object = placed.index;
            bestIndex[i] = placed.index;
        }
        for (Mask m = found; m != 0; m &= m - 1) {
            const int i = __builtin_ctzll(m);
            live->tMax[i] = records[i].t;
        }
    };
    for (const Placed& placed : unboundedObjects_) {
        test(placed);
    }
    if (boundedObjects_.size() == 1) {
        test(boundedObjects_.front());  // as in closestHit()
        return found;
    }
    // The walk reads the rays and limits only as it starts (kernel::traverse makes its PacketRays
    // of them before it enters a leaf), so it may walk `live` itself, which the objects then change:
    // a second copy of the packet, made when a plane had hit, would be read by nothing.
    // Lane i's walk limit tLimit[i] is its best hit's t once it has one (the walk starts from the
    // limits of `live`), so that each object's limits are taken for every lane of the packet at
    // once, without asking which lanes have a hit.
    struct Closest {
        const Scene& scene;
        const RayPacket& walked;
        std::optional<RayPacket>& live;
        HitRecord* records;
        std::uint32_t* bestIndex;
        Mask found;
    } closest{*this, live ? *live : rays, live, records, bestIndex, found};
    walkObjects(closest.walked, [](void* context, std::uint32_t first, std::uint32_t count, Mask entered, float* tLimit) {
        auto& c = *static_cast<Closest*>(context);
        if (!c.live) {
            c.live.emplace(c.walked);
        }
        RayPacket& leafRays = *c.live;
        leafRays.active = entered;
        for (std::uint32_t object = first; object < first + count; ++object) {
            const Placed& placed = c.scene.boundedObjects_[object];
            for (int i = 0; i < leafRays.size; ++i) {
                leafRays.tMax[i] = tieLimit(tLimit[i], placed.index, c.bestIndex[i]);
            }
            const Mask hit = placed.object->closestHits(leafRays, c.records);
            for (Mask m = hit; m != 0; m &= m - 1) {
                const int i = __builtin_ctzll(m);
                tLimit[i] = c.records[i].t;
                c.records[i].object = placed.index;
                c.bestIndex[i] = placed.index;
            }
            c.found |= hit;
        }
        return Mask{0};
    }, &closest);
    return closest.found;
}

RayPacket::Mask Scene::occluded(const RayPacket& rays) const {
    using Mask = RayPacket::Mask;
    Mask blocked = 0;
    if (!built_) {
        return rays.activeLanesWhere([&](int i) { return occluded(rays.ray[i], rays.tMax[i]); });
    }
    // `live`: the packet with the rays not yet known to be blocked active; the packet itself until
    // an object blocks one.
    std::optional<RayPacket> live;
    for (const Placed& placed : unboundedObjects_) {
        blocked |= placed.object->occluded(live ? *live : rays);
        if (blocked != 0) {
            if (!live) {
                live.emplace(rays);
            }
            live->active = rays.active & ~blocked;
            if (live->active == 0) {
                return blocked;
            }
        }
    }
    if (boundedObjects_.size() == 1) {
        return blocked | boundedObjects_.front().object->occluded(live ? *live : rays);  // as in occluded()
    }
    if (!live) {
        live.emplace(rays);
    }
    struct Any {
        const Scene& scene;
        RayPacket& live;
        Mask blocked;
    } any{*this, *live, blocked};
    const RayPacket walked = *live;
    walkObjects(walked, [](void* context, std::uint32_t first, std::uint32_t count, Mask entered, float*) {
        auto& a = *static_cast<Any*>(context);
        Mask done = 0;
        for (std::uint32_t object = first; object < first + count && done != entered; ++object) {
            a.live.active = entered & ~done;
            done |= a.scene.boundedObjects_[object].object->occluded(a.live);
        }
        a.blocked |= done;
        return done;
    }, &any);
    return any.blocked;
}

void Scene::walkObjects(const RayPacket& rays, kernel::PacketLeafVisitor visitLeaf, void* context) const {
    if (treeWidth(isa_) == 8) {
        kernel::traverse(isa_, topWide_, rays, visitLeaf, context);
    } else {
        kernel::traverse(isa_, topNarrow_, rays, visitLeaf, context);
    }
}

std::vector<bool> Scene::materialsInUse() const {
    std::vector<bool> used(materials_.size(), false);
    for (const auto& object : objects_) {
        const auto* soup = dynamic_cast<const TriangleSoup*>(object.get());
        if (soup == nullptr) {
            used[static_cast<std::size_t>(object->materialIndex())] = true;
            continue;
        }
        for (std::size_t i = 0; i < soup->triangleCount(); ++i) {
            used[static_cast<std::size_t>(soup->triangleMaterial(i))] = true;
        }
    }
    return used;
}

std::size_t Scene::triangleCount() const {
    std::size_t count = 0;
    for (const auto& object : objects_) {
        count += object->triangleCount();
    }
    return count;
}

AABB Scene::boundedObjectsBounds() const {
    AABB box;
    for (const auto& object : objects_) {
        const AABB objectBox = object->worldBounds();
        if (objectBox.bounded()) {
            box.grow(objectBox);
        }
    }
    return box;
}

}  // namespace tessera
