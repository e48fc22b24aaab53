#include "tessera/geometry/MeshGenerator.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <cmath>
#include <unordered_map>

namespace tessera {

Mesh makeIcosphere(int subdivisions, const glm::vec3& center, float radius, bool smoothNormals, int material) {
    // The 12 vertices of an icosahedron are the cyclic permutations of (0, +-1, +-phi).
    const float phi = (1.0f + std::sqrt(5.0f)) * 0.5f;
    std::vector<glm::vec3> unit = {
        {-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi}, {0, 1, phi},
        {0, -1, -phi}, {0, 1, -phi}, {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1},
    };
    for (glm::vec3& v : unit) {
        v = glm::normalize(v);
    }
    std::vector<std::array<std::uint32_t, 3>> triangles = {
        {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1},
    };
    for (int level = 0; level < subdivisions; ++level) {
        // Each edge's midpoint is made once and shared by the two triangles beside it.
        std::unordered_map<std::uint64_t, std::uint32_t> midpoints;
        midpoints.reserve(triangles.size() * 2);
        const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const std::uint64_t key = a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
            const auto found = midpoints.find(key);
            if (found != midpoints.end()) {
                return found->second;
            }
            unit.push_back(glm::normalize(unit[a] + unit[b]));
            const auto index = static_cast<std::uint32_t>(unit.size() - 1);
            midpoints.emplace(key, index);
            return index;
        };
        std::vector<std::array<std::uint32_t, 3>> finer;
        finer.reserve(triangles.size() * 4);
        for (const auto& t : triangles) {
            const std::uint32_t ab = midpoint(t[0], t[1]);
            const std::uint32_t bc = midpoint(t[1], t[2]);
            const std::uint32_t ca = midpoint(t[2], t[0]);
            finer.push_back({t[0], ab, ca});
            finer.push_back({t[1], bc, ab});
            finer.push_back({t[2], ca, bc});
            finer.push_back({ab, bc, ca});
        }
        triangles = std::move(finer);
    }

    Mesh mesh;
    mesh.positions.reserve(unit.size());
    mesh.uvs.reserve(unit.size());
    for (const glm::vec3& n : unit) {
        mesh.positions.push_back(center + radius * n);
        mesh.uvs.push_back({std::atan2(-n.z, n.x) * glm::one_over_two_pi<float>() + 0.5f,
                            1.0f - std::acos(glm::clamp(n.y, -1.0f, 1.0f)) * glm::one_over_pi<float>()});
    }
    if (smoothNormals) {
        mesh.normals = unit;
    }
    mesh.triangles = std::move(triangles);
    mesh.materials.assign(mesh.triangles.size(), material);
    return mesh;
}

std::uint64_t icosphereTriangleCount(int subdivisions) {
    return 20ull << (2 * subdivisions);
}

std::uint64_t cubeTriangleCount() {
    return 12;
}

std::uint64_t gridTriangleCount(std::uint64_t cellsX, std::uint64_t cellsZ) {
    return 2 * cellsX * cellsZ;
}

std::uint64_t latheTriangleBound(std::size_t profilePoints, int segments) {
    return 2ull * (profilePoints - 1) * static_cast<std::uint64_t>(segments);
}

Mesh makeCube(const glm::vec3& center, const glm::vec3& size, int material) {
    Mesh mesh;
    const glm::vec3 half = 0.5f * size;
    // For each face: its normal axis and sign; the two in-face axes are chosen so that
    // (u x v) points along the outward normal, which keeps the winding counter-clockwise.
    for (int axis = 0; axis < 3; ++axis) {
        for (float sign : {-1.0f, 1.0f}) {
            glm::vec3 normal(0.0f);
            normal[axis] = sign;
            glm::vec3 u(0.0f);
            glm::vec3 v(0.0f);
            u[(axis + 1) % 3] = 1.0f;
            v[(axis + 2) % 3] = 1.0f;
            if (sign < 0.0f) {
                std::swap(u, v);
            }
            const auto first = static_cast<std::uint32_t>(mesh.positions.size());
            const glm::vec2 corners[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            for (const glm::vec2& c : corners) {
                const glm::vec3 local = normal + (2.0f * c.x - 1.0f) * u + (2.0f * c.y - 1.0f) * v;
                mesh.positions.push_back(center + half * local);
                mesh.normals.push_back(normal);
                mesh.uvs.push_back(c);
            }
            mesh.triangles.push_back({first, first + 1, first + 2});
            mesh.triangles.push_back({first, first + 2, first + 3});
        }
    }
    mesh.materials.assign(mesh.triangles.size(), material);
    return mesh;
}

Mesh makeGrid(const glm::vec3& center, float sizeX, float sizeZ, int cellsX, int cellsZ, int material) {
    Mesh mesh;
    const auto columns = static_cast<std::uint32_t>(cellsX + 1);
    for (int j = 0; j <= cellsZ; ++j) {
        for (int i = 0; i <= cellsX; ++i) {
            const float u = static_cast<float>(i) / static_cast<float>(cellsX);
            const float v = static_cast<float>(j) / static_cast<float>(cellsZ);
            mesh.positions.push_back(center + glm::vec3((u - 0.5f) * sizeX, 0.0f, (0.5f - v) * sizeZ));
            mesh.normals.push_back({0.0f, 1.0f, 0.0f});
            mesh.uvs.push_back({u, v});
        }
    }
    for (int j = 0; j < cellsZ; ++j) {
        for (int i = 0; i < cellsX; ++i) {
            const auto a = static_cast<std::uint32_t>(j) * columns + static_cast<std::uint32_t>(i);
            const std::uint32_t b = a + 1;
            const std::uint32_t c = a + columns;
            const std::uint32_t d = c + 1;
            // (b - a) is +x and (c - a) is -z: (b - a) x (c - a) = +y.
            mesh.triangles.push_back({a, b, d});
            mesh.triangles.push_back({a, d, c});
        }
    }
    mesh.materials.assign(mesh.triangles.size(), material);
    return mesh;
}

Mesh makeLathe(const std::vector<glm::vec2>& profile, int segments, const glm::vec3& center, bool smoothNormals,
               int material) {
    Mesh mesh;
    const auto points = profile.size();
    const auto steps = static_cast<std::size_t>(segments);
    // Ring positions are shared: vertex (k, s) for profile point k and step s in [0, steps); the seam
    // repeats s = 0. A closed profile shares its last point's ring with its first.
    const bool closed = points > 2 && profile.front() == profile.back();
    const std::size_t rings = closed ? points - 1 : points;
    std::vector<std::uint32_t> ringStart(rings);
    for (std::size_t k = 0; k < rings; ++k) {
        ringStart[k] = static_cast<std::uint32_t>(mesh.positions.size());
        const glm::vec2 point = profile[k];
        const std::size_t count = point.x == 0.0f ? 1 : steps;  // one vertex on the axis
        for (std::size_t s = 0; s < count; ++s) {
            const float angle = glm::two_pi<float>() * static_cast<float>(s) / static_cast<float>(steps);
            mesh.positions.push_back(center + glm::vec3(point.x * std::cos(angle), point.y, point.x * std::sin(angle)));
            mesh.uvs.push_back({static_cast<float>(s) / static_cast<float>(steps),
                                static_cast<float>(k) / static_cast<float>(points - 1)});
        }
    }
    const auto vertex = [&](std::size_t k, std::size_t s) {
        const std::size_t ring = k % rings;
        return profile[ring].x == 0.0f ? ringStart[ring] : ringStart[ring] + static_cast<std::uint32_t>(s % steps);
    };
    for (std::size_t k = 0; k + 1 < points; ++k) {
        const bool lowerOnAxis = profile[k].x == 0.0f;
        const bool upperOnAxis = profile[k + 1].x == 0.0f;
        if (lowerOnAxis && upperOnAxis) {
            continue;  // a stretch along the axis sweeps no area
        }
        for (std::size_t s = 0; s < steps; ++s) {
            // Quad (k, s), (k + 1, s), (k + 1, s + 1), (k, s + 1): with the profile's outside on its
            // right, ((k+1, s) - (k, s)) x ((k+1, s+1) - (k, s)) points outward.
            const std::uint32_t a = vertex(k, s);
            const std::uint32_t b = vertex(k + 1, s);
            const std::uint32_t c = vertex(k + 1, s + 1);
            const std::uint32_t d = vertex(k, s + 1);
            if (!upperOnAxis) {
                mesh.triangles.push_back({a, b, c});
            }
            if (!lowerOnAxis) {
                mesh.triangles.push_back({a, c, d});
            }
        }
    }
    if (smoothNormals) {
        mesh.normals = angleWeightedNormals(mesh.positions, mesh.triangles);
    }
    mesh.materials.assign(mesh.triangles.size(), material);
    return mesh;
}

}  // namespace tessera
