#pragma once

#include "tessera/core/OrthonormalBasis.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <limits>

namespace tessera {

// An orthonormal frame at a surface point, for tangent-space normal maps and bump maps: tangent
// along dp/du, bitangent on the side of dp/dv, normal the shading normal.
struct TangentFrame {
    glm::vec3 tangent{1.0f, 0.0f, 0.0f};
    glm::vec3 bitangent{0.0f, 1.0f, 0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    // Scene units per unit of u and of v along tangent and bitangent (|dp/du|, |dp/dv|), or 1 where the
    // uv map gives none (the fallback frame).
    float unitsPerU = 1.0f;
    float unitsPerV = 1.0f;

    glm::vec3 toWorld(const glm::vec3& local) const { return local.x * tangent + local.y * bitangent + local.z * normal; }
};

// The frame around the unit normal `n` from the surface derivatives: the tangent is dp/du with its
// component along n removed (Gram-Schmidt, done twice so that the result is orthogonal to rounding:
// "twice is enough", Giraud et al. 2005, Numer. Math. 101), and the bitangent n x tangent, turned to
// dp/dv's side (meshes may mirror their uvs). Where dp/du is zero or parallel to n (a sphere's poles,
// a cone's apex, a mesh without uvs or with degenerate ones) it starts from dp/dv instead, and where
// both fail it is the basis of Duff et al. 2017 around n. The result is orthonormal and finite for
// every unit n and every finite dp/du, dp/dv.
inline TangentFrame tangentFrame(const glm::vec3& n, const glm::vec3& dpdu, const glm::vec3& dpdv) {
    // d without its component along n, normalized; false where less than float epsilon of d's length
    // (squared) is left, which is rounding noise rather than a direction.
    const auto perpendicular = [&n](const glm::vec3& d, glm::vec3& out) {
        glm::vec3 p = d - glm::dot(d, n) * n;
        const float p2 = glm::dot(p, p);
        if (!(p2 > std::numeric_limits<float>::epsilon() * glm::dot(d, d)) || !std::isfinite(p2)) {
            return false;
        }
        p /= std::sqrt(p2);
        out = glm::normalize(p - glm::dot(p, n) * n);
        return true;
    };
    TangentFrame frame;
    frame.normal = n;
    const float du = glm::length(dpdu);
    const float dv = glm::length(dpdv);
    if (perpendicular(dpdu, frame.tangent)) {
        frame.bitangent = glm::cross(n, frame.tangent);
        if (glm::dot(frame.bitangent, dpdv) < 0.0f) {
            frame.bitangent = -frame.bitangent;
        }
        frame.unitsPerU = du;
        frame.unitsPerV = dv > 0.0f && std::isfinite(dv) ? dv : du;
    } else if (perpendicular(dpdv, frame.bitangent)) {
        frame.tangent = glm::cross(frame.bitangent, n);
        frame.unitsPerU = frame.unitsPerV = dv;
    } else {
        orthonormalBasis(n, frame.tangent, frame.bitangent);
    }
    return frame;
}

}  // namespace tessera
