#pragma once

#include "tessera/core/AABB.hpp"
#include "tessera/core/Ray.hpp"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <cstddef>
#include <cstdint>

namespace tessera {

// An affine map from an object's local space to world space, with the inverse kept beside it.
// Objects intersect rays in local space (instancing): the world ray is carried into local space, so a
// moved, rotated or scaled object never changes its own geometry. The maps between the spaces are
// inline: every ray of a transformed object passes toLocal and every hit the three maps to world
// space, where an out-of-line call cost more than the arithmetic (docs/performance.md, "Cornell-Water
// and single rays, fourth step"). Each returns its argument as it is for the identity.
class Transform {
public:
    Transform() = default;  // identity
    explicit Transform(const glm::mat4& worldFromLocal);

    // worldFromLocal = translate * rotateZ * rotateY * rotateX * scale; angles in degrees.
    static Transform fromComponents(const glm::vec3& translate, const glm::vec3& rotateDegrees,
                                    const glm::vec3& scale);

    bool isIdentity() const { return identity_; }
    Ray toLocal(const Ray& worldRay) const;
    // The same for the rays of `lanes` (bit i: worldRays[i]) in groups of four: every ray i of a
    // group 4g to 4g + 3 that holds a bit of `lanes` goes into localRays[i] with exactly the bits
    // toLocal() gives it alone, the lanes of the group outside `lanes` too; the groups without a bit
    // are left as they are. It is how a packet of up to 64 rays enters an object's space
    // (Object::closestHits): four rays a time, one coordinate of the four in each lane of a register.
    // Contract: both arrays have every entry of each group that holds a bit of `lanes` (a
    // RayPacket's 64 rays have all), and the worldRays of those groups are initialised.
    void toLocal(const Ray* worldRays, std::uint64_t lanes, Ray* localRays) const;
    glm::vec3 pointToWorld(const glm::vec3& localPoint) const;
    // Tangent vectors (differences of points) transform by the linear part; their length scales.
    glm::vec3 vectorToWorld(const glm::vec3& localVector) const;
    // Normals transform by the inverse transpose; the result has unit length.
    glm::vec3 normalToWorld(const glm::vec3& localNormal) const;
    // The same three maps for `count` vec3s at once (how a packet's described hits reach world
    // space, Object::describe of a packet's lanes): in[k] is the vec3 at byte offset k * inStride from
    // `in` (a field of an array of structures), and out[k] gets exactly the bits that
    // pointToWorld(in[k]) (vectorToWorld, normalToWorld) gives it alone. Four vec3s at a time, one per
    // lane of a register. Contract: in[0..count) are readable vec3s and out has count entries.
    void pointsToWorld(const glm::vec3* in, std::size_t inStride, int count, glm::vec3* out) const;
    void vectorsToWorld(const glm::vec3* in, std::size_t inStride, int count, glm::vec3* out) const;
    void normalsToWorld(const glm::vec3* in, std::size_t inStride, int count, glm::vec3* out) const;
    AABB boundsToWorld(const AABB& localBounds) const;
    const glm::mat4& worldFromLocal() const { return worldFromLocal_; }

private:
    static glm::vec3 pointThrough(const glm::mat4& m, const glm::vec3& p);
    // Through the upper left 3 x 3 of a mat4 or through a mat3.
    template <class Matrix>
    static glm::vec3 vectorThrough(const Matrix& m, const glm::vec3& v);

    glm::mat4 worldFromLocal_{1.0f};
    glm::mat4 localFromWorld_{1.0f};
    glm::mat3 normalToWorld_{1.0f};
    bool identity_ = true;
};

// GLM's products written out coordinate by coordinate, so that the compiler sees each coordinate's
// products and sums in scalar registers rather than GLM's vec4 temporaries: mat4 * vec4(p, 1) is
// (c0 p.x + c1 p.y) + (c2 p.z + c3 * 1) and mat3 * v is (c0 v.x + c1 v.y) + c2 v.z (c: the columns;
// GLM's detail/type_mat4x4.inl and type_mat3x3.inl), each coordinate rounded in that order, and
// c3 * 1 is c3 exactly. So each returns the bits of GLM's product.
inline glm::vec3 Transform::pointThrough(const glm::mat4& m, const glm::vec3& p) {
    return {(m[0][0] * p.x + m[1][0] * p.y) + (m[2][0] * p.z + m[3][0]),
            (m[0][1] * p.x + m[1][1] * p.y) + (m[2][1] * p.z + m[3][1]),
            (m[0][2] * p.x + m[1][2] * p.y) + (m[2][2] * p.z + m[3][2])};
}

template <class Matrix>
inline glm::vec3 Transform::vectorThrough(const Matrix& m, const glm::vec3& v) {
    return {(m[0][0] * v.x + m[1][0] * v.y) + m[2][0] * v.z, (m[0][1] * v.x + m[1][1] * v.y) + m[2][1] * v.z,
            (m[0][2] * v.x + m[1][2] * v.y) + m[2][2] * v.z};
}

inline Ray Transform::toLocal(const Ray& worldRay) const {
    if (identity_) {
        return worldRay;
    }
    return {pointThrough(localFromWorld_, worldRay.origin), vectorThrough(localFromWorld_, worldRay.direction)};
}

inline glm::vec3 Transform::pointToWorld(const glm::vec3& localPoint) const {
    return identity_ ? localPoint : pointThrough(worldFromLocal_, localPoint);
}

inline glm::vec3 Transform::vectorToWorld(const glm::vec3& localVector) const {
    return identity_ ? localVector : vectorThrough(worldFromLocal_, localVector);
}

inline glm::vec3 Transform::normalToWorld(const glm::vec3& localNormal) const {
    return glm::normalize(identity_ ? localNormal : vectorThrough(normalToWorld_, localNormal));
}

}  // namespace tessera
