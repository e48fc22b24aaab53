#pragma once

#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/Warnings.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tessera {

// What a built OBJ mesh depends on, besides its MTL files (which an entry holds and checks
// itself): the OBJ file's content (its size and a hash of its bytes, so that a file rewritten
// misses and one only touched or copied back hits), the options that change its triangles, and
// the tree settings. The path names the entry and is checked too. Transforms do not count: a mesh
// with one is cached in its own (local) space, and the transform is applied to the object
// afterwards; a mesh without one is in render space, translated by `renderOrigin` (the camera's
// eye) before its tree was built.
struct MeshCacheKey {
    std::string objPath;  // absolute, as the entry's name and its messages give it
    std::uint64_t objBytes = 0;
    std::uint64_t objContentHash = 0;  // checksum() of the OBJ's bytes
    bool smooth = false;
    bool materialOverride = false;  // the scene gives the whole mesh one material
    TreeSettings tree;
    glm::dvec3 renderOrigin{0.0};

    // The key of the mesh made from `objText`, the OBJ's bytes as they were parsed: an entry is
    // stored under the content its mesh was made from, even if the file changed after keyOf read it.
    void setContent(const std::string& objText);
};

// A mesh as the cache holds it: its soup, with its triangles' materials numbered in the OBJ's own
// way (-1 for the default material, k for the k-th MTL material), and what makes its materials.
struct CachedMesh {
    TriangleSoup::Parts parts;  // checked for consistency (BlockedTriangles::checkConsistency)
    ObjMaterialFiles materialFiles;
    Warnings textWarnings;  // the OBJ's and MTL files' warnings when it was first loaded

    std::size_t triangleCount() const { return parts.shading.size(); }
    // The soup, moved out of this mesh, its triangles' materials made scene indices:
    // sceneMaterials[k] for the k-th MTL material, `defaultMaterial` for the others (and for all of
    // them where sceneMaterials is empty: a material override).
    std::unique_ptr<TriangleSoup> makeSoup(const std::vector<int>& sceneMaterials, int defaultMaterial,
                                           bool cullBackfaces, TriangleTest test);
};

// A cache of loaded and built OBJ meshes on disk, one file per mesh and set of options, so that a
// second load of an unchanged OBJ reads its triangles and trees instead of parsing and building
// them (docs/performance.md, "Loading meshes"). The folder is the user's cache folder
// ($XDG_CACHE_HOME/tessera, else ~/.cache/tessera, found by the app) or any other; it is made when
// the first entry is written. Nothing it finds is trusted: an entry is used only if its format,
// the layout of the geometry arrays, its key and its MTL files match, its arrays fit the file's
// size and its checksum is right; anything else is a miss with a note, and the entry is written
// anew after the build. Entries are written under a temporary name of their own (mkstemp, in the
// cache folder) and renamed into place (io/AtomicFile), so that several processes can share the
// folder: a reader, in this process or another, sees a whole entry or none, and of two writers of
// one entry the last rename wins, whole. A cache that cannot be written is no cache: loading goes
// on, with a note.
class MeshCache {
public:
    // No cache: find() always misses and store() writes nothing.
    MeshCache() = default;
    explicit MeshCache(std::string folder) : folder_(std::move(folder)) {}

    bool enabled() const { return !folder_.empty(); }
    const std::string& folder() const { return folder_; }

    // The key of the OBJ file at `objPath` as it is now: its bytes are read and hashed (in pieces,
    // without holding the file). nullopt when the file cannot be read as a regular file (loading it
    // then says why).
    static std::optional<MeshCacheKey> keyOf(const std::string& objPath, const ObjOptions& options,
                                             const TreeSettings& tree, const glm::dvec3& renderOrigin);

    // The entry's file for `key`: named by a hash of the path, the options and the tree settings,
    // so that a changed OBJ, or one seen from another eye, replaces its own entry.
    std::string entryPath(const MeshCacheKey& key) const;

    // The box around the OBJ's positions in its own coordinates (objPositionBounds), from the entry
    // of `key` (whatever its render origin) if it is one of the OBJ as it is now: the automatic
    // camera of a preview needs it before the render origin is known.
    std::optional<AABB> positionBounds(const MeshCacheKey& key) const;

    // The mesh of `key` if the cache holds it and every MTL file the entry records is, by
    // `mtlFiles`, what it was; nullopt otherwise, with a note in `notes` saying why (none, other
    // options or another tessera, changed, damaged).
    std::optional<CachedMesh> find(const MeshCacheKey& key, const MtlSource& mtlFiles,
                                   std::vector<std::string>& notes) const;

    // Writes the entry of `key`: `soup` (built from the mesh that loadObj made with `details`, its
    // triangles' materials scene indices, `defaultMaterial` for faces without an MTL material).
    // A failure is a note, never an error.
    void store(const MeshCacheKey& key, const ObjLoadDetails& details, int defaultMaterial, const TriangleSoup& soup,
               std::vector<std::string>& notes) const;

private:
    std::string folder_;
};

// A 64-bit hash of bytes, for telling a damaged or changed file from the one that was hashed:
// XXH3-64 of xxHash (Yann Collet, https://github.com/Cyan4973/xxHash), as Debian's libxxhash
// computes it, with `seed` as its seed (chained over several arrays, each hash the next
// one's seed). Any change gives another value with a chance near 1 - 2^-64; not a defence against
// bytes made to collide.
std::uint64_t checksum(const void* data, std::size_t size, std::uint64_t seed = 0);

}  // namespace tessera
