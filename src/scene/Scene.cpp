#include "tessera/scene/Scene.hpp"

#include "tessera/geometry/TriangleSoup.hpp"

#include <glm/gtx/component_wise.hpp>

#include <cmath>

namespace tessera {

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

void Scene::build() {
    boundedObjects_.clear();
    unboundedObjects_.clear();
    std::vector<const Object*> bounded;
    std::vector<AABB> boxes;
    for (const auto& object : objects_) {
        const AABB box = object->worldBounds();
        if (box.bounded()) {
            bounded.push_back(object.get());
            boxes.push_back(box);
        } else {
            unboundedObjects_.push_back(object.get());
        }
    }
    // One object per leaf: an object test costs far more than a box test.
    topLevel_.build(boxes, 1, AABBoxTree::Builder::sah);
    for (std::uint32_t index : topLevel_.takePrimitiveOrder()) {
        boundedObjects_.push_back(bounded[index]);
    }
    const AABB all = boundedObjectsBounds();
    const float longest = all.empty() ? 0.0f : glm::compMax(all.extent());
    scale_ = longest > 0.0f && std::isfinite(longest) ? longest : 1.0f;
    built_ = true;
}

bool Scene::intersect(const Ray& ray, float tMax, SurfaceHit& hit) const {
    bool found = false;
    if (!built_) {
        for (const auto& object : objects_) {
            if (object->intersect(ray, tMax, hit)) {
                tMax = hit.t;
                found = true;
            }
        }
        return found;
    }
    for (const Object* object : unboundedObjects_) {
        if (object->intersect(ray, tMax, hit)) {
            tMax = hit.t;
            found = true;
        }
    }
    if (boundedObjects_.size() == 1) {
        // The top-level tree is then one leaf, whose box test only culls: the object's own test
        // decides (a mesh's starts with the same box), so the walk is skipped.
        return boundedObjects_.front()->intersect(ray, tMax, hit) || found;
    }
    topLevel_.traverse(ray, tMax, [&](std::uint32_t first, std::uint32_t count, float& tLimit) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            if (boundedObjects_[i]->intersect(ray, tLimit, hit)) {
                tLimit = hit.t;
                found = true;
            }
        }
        return false;
    });
    return found;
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
    for (const Object* object : unboundedObjects_) {
        if (object->occluded(ray, tMax)) {
            return true;
        }
    }
    if (boundedObjects_.size() == 1) {
        return boundedObjects_.front()->occluded(ray, tMax);  // as in intersect()
    }
    bool blocked = false;
    float tLimit = tMax;
    topLevel_.traverse(ray, tLimit, [&](std::uint32_t first, std::uint32_t count, float&) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            if (boundedObjects_[i]->occluded(ray, tMax)) {
                blocked = true;
                return true;
            }
        }
        return false;
    });
    return blocked;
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
            used[static_cast<std::size_t>(soup->triangle(i).materialIndex)] = true;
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
