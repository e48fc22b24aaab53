#pragma once

#include "tessera/geometry/Mesh.hpp"

#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tessera {

// Meshes made from parameters, for tests, benchmarks and scenes that need no file. Triangles wind
// counter-clockwise seen from outside (their geometric normal points out); every triangle gets
// `material`.

// An icosahedron whose every subdivision splits each triangle into four and projects the new
// vertices onto the sphere: 20 * 4^subdivisions triangles (level 7: 327,680), sharing vertices.
// With smooth normals, each vertex carries the exact sphere normal; uvs are the sphere's.
Mesh makeIcosphere(int subdivisions, const glm::vec3& center, float radius, bool smoothNormals, int material);
// The triangles of makeIcosphere(subdivisions, ...): 20 * 4^subdivisions. Contract: 0 <= subdivisions <= 30.
std::uint64_t icosphereTriangleCount(int subdivisions);

// An axis-aligned box of the given full size: 12 triangles over 24 vertices (each face has its own
// four, so normals and uvs stay flat per face).
Mesh makeCube(const glm::vec3& center, const glm::vec3& size, int material);
// The triangles of makeCube: 12.
std::uint64_t cubeTriangleCount();

// A flat grid in the y = center.y plane facing +y, `size` along x and z, split into
// cellsX x cellsZ squares of two triangles each; uv run from 0 to 1 across it.
Mesh makeGrid(const glm::vec3& center, float sizeX, float sizeZ, int cellsX, int cellsZ, int material);
// The triangles of makeGrid(..., cellsX, cellsZ, ...): two per cell.
std::uint64_t gridTriangleCount(std::uint64_t cellsX, std::uint64_t cellsZ);

// A surface of revolution (a lathe): the profile, points (r, y) with r >= 0 in the half-plane of a
// radius and the y axis, is swept around the vertical axis through `center` in `segments` steps.
// The profile runs with the outside on its right when r points right and y up: bottom to top for the
// outer wall of a cup, inward along the bottom and outward along a top cap (so [0, 0], [r, 0], [r, h],
// [0, h] is a closed cylinder). A profile whose last point equals its first makes a closed ring (a
// torus from a circle). Points on the axis (r = 0) become one vertex per ring position, and the
// triangles that would have no area there are left out. Every ring position is computed once and
// shared, also across the seam at angle 0, so a closed profile gives a closed mesh. uv: u = angle /
// 2 pi, v = index along the profile / (points - 1). With smoothNormals, angle-weighted vertex normals.
// Contract: profile.size() >= 2, segments >= 3, every r >= 0 and finite.
Mesh makeLathe(const std::vector<glm::vec2>& profile, int segments, const glm::vec3& center, bool smoothNormals,
               int material);
// The most triangles makeLathe makes of `profilePoints` points in `segments` steps: two per quad,
// 2 * segments * (profilePoints - 1); points on the axis make fewer.
std::uint64_t latheTriangleBound(std::size_t profilePoints, int segments);

}  // namespace tessera
