#pragma once

#include "tessera/bench/BenchTables.hpp"

#include <string>

namespace tessera {

// `tessera bench load MESH.obj` (docs/performance.md, "Loading meshes"): how long an OBJ takes to
// load, beside tinyobjloader's own parse of it, the yardstick of issue 16 (tessera's load up to
// the triangles the builder takes within 1.2x of it). Rows: tinyobjloader's LoadObj of the file
// alone (as tessera calls it: no triangulation, the MTL files read); tessera's loadObj (the file
// read, every number and index checked, parsed by tinyobjloader, polygons split, vertices shared:
// the mesh the builder takes); the tree build of that mesh; and `tessera render MESH.obj`'s whole
// load (the preview scene: bounds, mesh, trees, scene tree) without the mesh cache, writing a
// cache entry, and reading it (the second load of an unchanged file). The cache rows use a
// temporary cache folder of their own, removed afterwards; with `cache` false they are left out.
// Each time is the median, minimum and maximum of `repeats` runs after one warm-up run.
BenchTable loadTable(const std::string& objPath, int repeats, int threads, bool cache);

}  // namespace tessera
