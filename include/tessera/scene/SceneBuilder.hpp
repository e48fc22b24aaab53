#pragma once

#include "tessera/core/Transform.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/scene/Scene.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace tessera {

// An object as a scene file describes it, before it is made: a shape that is ready, or a mesh
// whose tree is still to be built. Loaders record objects; buildScene makes them.
struct ObjectRecord {
    std::unique_ptr<Object> shape;  // a sphere, plane or cone, or a mesh made already; null for a mesh to build
    Mesh mesh;                      // a mesh's triangles, with their materials
    bool cullBackfaces = false;     // a mesh's triangles are invisible from behind
    std::optional<int> material;    // the object's material; unset, a mesh keeps its triangles'
    std::optional<Transform> transform;  // renderFromLocal; unset, the object is in render space
    // Set: this mesh is the one of the earlier record with this index (the same OBJ file read the
    // same way), and `mesh` is empty; the object shares that record's built soup (TriangleSoup's
    // copies share their arrays) rather than building it again.
    std::optional<std::size_t> meshOf;
    // Called with the mesh once it is built (the mesh cache stores it, io/MeshCache); may be empty,
    // and is for a record with `meshOf`, whose mesh is not built.
    std::function<void(const TriangleSoup&)> built;

    std::uint64_t triangleCount() const { return shape ? shape->triangleCount() : mesh.triangles.size(); }
};

// Makes every recorded object in order (each mesh becomes a TriangleSoup under its own tree, and
// a record with `meshOf` a copy of that record's soup, which shares its triangles and tree: N
// objects that share a mesh build and hold it once), adds it to `scene` and builds the scene's
// top-level tree. Meshes of up to 131,072 triangles are built side by side on the OpenMP threads,
// larger ones in turn on all of them; the scene is the same for any thread count. Returns the
// seconds spent building trees. The records' meshes are consumed.
double buildScene(std::vector<ObjectRecord>& records, const TreeSettings& tree, TriangleTest test, Scene& scene);

}  // namespace tessera
