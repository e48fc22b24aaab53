#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace tessera {

// An indexed triangle mesh, as the OBJ loader and the mesh generators make it: each vertex has a
// position and, when the mesh has them, a normal and a uv; each triangle names three vertices and a
// scene material.
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // empty, or one per vertex
    std::vector<glm::vec2> uvs;      // empty, or one per vertex
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<int> materials;      // one per triangle: an index into the scene's materials

    std::size_t vertexCount() const { return positions.size(); }
};

// Angle-weighted vertex normals (Thürmer and Wüthrich 1998, "Computing Vertex Normals from
// Polygonal Facets", JGT 3(1)): each triangle adds its unit normal times its interior angle at the
// vertex. Zero-area triangles add nothing; a vertex that only they touch gets a zero normal, which
// shading replaces by the geometric normal.
std::vector<glm::vec3> angleWeightedNormals(const std::vector<glm::vec3>& positions,
                                            const std::vector<std::array<std::uint32_t, 3>>& triangles);

}  // namespace tessera
