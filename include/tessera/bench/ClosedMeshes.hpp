#pragma once

#include "tessera/core/Ray.hpp"
#include "tessera/geometry/Mesh.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tessera {

// The watertightness workload: closed meshes and rays from inside them, which must all hit. The
// bench's intersector table counts the rays that leak; tests/geometry/StabilityTest.cpp holds every
// triangle test to zero leaks on the same meshes.

// The closed meshes of the hard-case suite's case 1 (tests/geometry/StabilityTest.cpp): icospheres of levels
// 0 to 7, a box whose sides are not powers of two, and a level-3 icosphere whose vertices move
// radially by random factors in [0.7, 1.3] (still closed, no longer convex). `interior` is a point
// inside each from which every ray must hit.
struct ClosedMeshCase {
    std::string name;
    Mesh mesh;
    glm::vec3 interior;
};
std::vector<ClosedMeshCase> closedMeshCases();

// The distance from `point` to the nearest triangle plane of the mesh: a lower bound on its distance
// to the surface, so that the ball of that radius around an interior point lies inside the mesh.
double distanceToNearestPlane(const Mesh& mesh, const glm::dvec3& point);

// `count` rays from points inside the mesh (in a ball around `interior` of half the distance to the
// nearest triangle plane; every 16th exactly at `interior`): 30 % aimed exactly at vertices, 40 % at
// points of edges (midpoints and float lerps of the endpoints), 30 % in uniform random directions,
// of which every 8th has one or two direction components exactly +0 or -0. Half of the aimed rays
// keep the direction target - origin unnormalized, half are normalized. Deterministic in `seed`
// (PCG32, include/tessera/core/Random.hpp).
std::vector<Ray> closedMeshProbeRays(const Mesh& mesh, const glm::vec3& interior, int count, std::uint64_t seed);

}  // namespace tessera
