#include "tessera/bench/ClosedMeshes.hpp"

#include "tessera/core/Random.hpp"
#include "tessera/geometry/MeshGenerator.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tessera {

std::vector<ClosedMeshCase> closedMeshCases() {
    std::vector<ClosedMeshCase> cases;
    // Off-origin center and a radius that is not a power of two, so vertex coordinates carry rounding.
    const glm::vec3 center(0.5f, -0.25f, 1.0f);
    for (int level = 0; level <= 7; ++level) {
        cases.push_back({"icosphere level " + std::to_string(level), makeIcosphere(level, center, 1.5f, false, 0),
                         center});
    }
    cases.push_back({"cube", makeCube({0.3f, -0.7f, 0.2f}, {2.0f, 1.3f, 0.7f}, 0), {0.3f, -0.7f, 0.2f}});
    const glm::vec3 perturbedCenter(2.0f, -1.0f, 3.0f);
    Mesh perturbed = makeIcosphere(3, perturbedCenter, 1.0f, false, 0);
    Random random(20240607u, 1u);
    for (glm::vec3& p : perturbed.positions) {
        p = perturbedCenter + (p - perturbedCenter) * (0.7f + 0.6f * random.nextFloat());
    }
    cases.push_back({"perturbed icosphere", std::move(perturbed), perturbedCenter});
    return cases;
}

namespace {

glm::vec3 uniformDirection(Random& random) {
    const float z = 1.0f - 2.0f * random.nextFloat();
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = glm::two_pi<float>() * random.nextFloat();
    return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

double distanceToNearestPlane(const Mesh& mesh, const glm::dvec3& point) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 p0(mesh.positions[t[0]]);
        const glm::dvec3 n =
            glm::normalize(glm::cross(glm::dvec3(mesh.positions[t[1]]) - p0, glm::dvec3(mesh.positions[t[2]]) - p0));
        nearest = std::min(nearest, std::fabs(glm::dot(point - p0, n)));
    }
    return nearest;
}

std::vector<Ray> closedMeshProbeRays(const Mesh& mesh, const glm::vec3& interior, int count, std::uint64_t seed) {
    Random random(seed, 7u);
    const auto radius = static_cast<float>(0.5 * distanceToNearestPlane(mesh, glm::dvec3(interior)));
    const auto index = [&](std::size_t size) {
        return std::min(size - 1, static_cast<std::size_t>(random.nextFloat() * static_cast<float>(size)));
    };
    const auto origin = [&](int i) {
        if (i % 16 == 0) {
            return interior;
        }
        for (;;) {
            const glm::vec3 offset(2.0f * random.nextFloat() - 1.0f, 2.0f * random.nextFloat() - 1.0f,
                                   2.0f * random.nextFloat() - 1.0f);
            if (glm::dot(offset, offset) <= 1.0f) {
                return interior + radius * offset;
            }
        }
    };
    const auto aimed = [](const glm::vec3& from, const glm::vec3& target, int i) {
        const glm::vec3 raw = target - from;
        return Ray{from, i % 2 == 0 ? raw : glm::normalize(raw)};
    };
    std::vector<Ray> rays;
    rays.reserve(static_cast<std::size_t>(count));
    const int towardVertices = count * 3 / 10;
    const int towardEdges = count * 4 / 10;
    for (int i = 0; i < towardVertices; ++i) {
        const auto n = static_cast<std::size_t>(i);
        const std::size_t vertex = n < mesh.positions.size() ? n : index(mesh.positions.size());
        rays.push_back(aimed(origin(i), mesh.positions[vertex], i));
    }
    for (int i = 0; i < towardEdges; ++i) {
        const auto& t = mesh.triangles[index(mesh.triangles.size())];
        const auto corner = static_cast<std::size_t>(i % 3);
        const glm::vec3& a = mesh.positions[t[corner]];
        const glm::vec3& b = mesh.positions[t[(corner + 1) % 3]];
        const glm::vec3 target = (i / 2) % 2 == 0 ? 0.5f * (a + b) : a + random.nextFloat() * (b - a);
        rays.push_back(aimed(origin(i), target, i));
    }
    for (int i = static_cast<int>(rays.size()); i < count; ++i) {
        glm::vec3 direction = uniformDirection(random);
        if (i % 8 == 0) {
            // One or two components exactly zero, of either sign: axis-parallel and in-plane rays.
            const int axis = i / 8 % 3;
            direction[axis] = (i / 24) % 2 == 0 ? 0.0f : -0.0f;
            if ((i / 48) % 2 == 0) {
                direction[(axis + 1) % 3] = 0.0f;
            }
            if (!(glm::dot(direction, direction) > 0.0f)) {
                direction[(axis + 2) % 3] = 1.0f;
            }
        }
        rays.push_back({origin(i), direction});
    }
    return rays;
}

}  // namespace tessera
