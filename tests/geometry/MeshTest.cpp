// Triangle meshes end to end: the generators (icosphere, cube, grid) and their topology, angle-weighted
// vertex normals, the OBJ/MTL loader (written into temporary folders by each test), mesh objects in
// scene files, the scene's top-level tree against a scene that tests every object in turn, the depth
// AOV against a brute-force loop over every triangle, and the third-party scenes in ../shared/scenes.
#include "tessera/appearance/Material.hpp"
#include "tessera/core/AABB.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Ray.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Camera.hpp"
#include "tessera/scene/Scene.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace {

using namespace tessera;
namespace fs = std::filesystem;
using nlohmann::json;

constexpr float inf = std::numeric_limits<float>::infinity();

// ------------------------------------------------------------------------------------------------
// Helpers
// ------------------------------------------------------------------------------------------------

// A folder of its own for the running test, named after the suite, the test and the process, and
// removed with everything in it when the test ends.
class TempFolder {
public:
    TempFolder() {
        const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() / (std::string("tessera-") + info->test_suite_name() + "-" + info->name() +
                                             "-" + std::to_string(static_cast<long>(getpid())));
        std::error_code ec;
        fs::remove_all(path_, ec);
        fs::create_directories(path_);
    }
    ~TempFolder() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;

    const fs::path& path() const { return path_; }
    std::string file(const std::string& relative) const { return (path_ / relative).string(); }
    // Writes `text` to `relative` (creating its folders) and returns the full path.
    std::string write(const std::string& relative, const std::string& text) const {
        const fs::path target = path_ / relative;
        fs::create_directories(target.parent_path());
        std::ofstream out(target, std::ios::binary);
        out << text;
        out.close();
        EXPECT_TRUE(out.good()) << "could not write " << target;
        return target.string();
    }

private:
    fs::path path_;
};

// Every index names a vertex, and the per-vertex and per-triangle arrays have their sizes.
::testing::AssertionResult wellFormed(const Mesh& mesh) {
    const std::size_t vertices = mesh.vertexCount();
    if (!mesh.normals.empty() && mesh.normals.size() != vertices) {
        return ::testing::AssertionFailure() << mesh.normals.size() << " normals for " << vertices << " vertices";
    }
    if (!mesh.uvs.empty() && mesh.uvs.size() != vertices) {
        return ::testing::AssertionFailure() << mesh.uvs.size() << " uvs for " << vertices << " vertices";
    }
    if (mesh.materials.size() != mesh.triangles.size()) {
        return ::testing::AssertionFailure() << mesh.materials.size() << " materials for " << mesh.triangles.size()
                                             << " triangles";
    }
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        for (std::uint32_t v : mesh.triangles[i]) {
            if (v >= vertices) {
                return ::testing::AssertionFailure()
                       << "triangle " << i << " names vertex " << v << " of " << vertices;
            }
        }
    }
    return ::testing::AssertionSuccess();
}

// Runs `f` and checks that it throws tessera::Error with exit code badInput and a message holding
// every one of `needles`.
::testing::AssertionResult throwsBadInput(const std::function<void()>& f, const std::vector<std::string>& needles) {
    try {
        f();
    } catch (const Error& error) {
        const std::string message = error.what();
        if (error.code() != ExitCode::badInput) {
            return ::testing::AssertionFailure() << "exit code " << static_cast<int>(error.code())
                                                 << " instead of badInput (3); message: " << message;
        }
        for (const std::string& needle : needles) {
            if (message.find(needle) == std::string::npos) {
                return ::testing::AssertionFailure() << "message '" << message << "' does not contain '" << needle << "'";
            }
        }
        return ::testing::AssertionSuccess() << message;
    } catch (const std::exception& other) {
        return ::testing::AssertionFailure() << "threw a non-tessera exception: " << other.what();
    }
    return ::testing::AssertionFailure() << "did not throw";
}

// The warnings' texts, one per line, for failure messages.
std::string texts(const Warnings& warnings) {
    std::string all;
    for (const Warning& warning : warnings) {
        all += warning.text + "\n";
    }
    return all;
}

// A scene holding one default material (index 0) for loadObj to give faces without one.
struct ObjScene {
    Scene scene;
    tessera::Warnings warnings;
    int defaultMaterial;
    ObjScene() {
        Material fallback;
        fallback.name = "default";
        defaultMaterial = scene.addMaterial(fallback);
    }
    Mesh load(const std::string& path, const ObjOptions& options = {}) {
        return loadObj(path, options, defaultMaterial, scene, warnings);
    }
};

float triangleArea(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    return 0.5f * glm::length(glm::cross(b - a, c - a));
}

float meshArea(const Mesh& mesh) {
    float area = 0.0f;
    for (const auto& t : mesh.triangles) {
        area += triangleArea(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
    }
    return area;
}

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(a) << 32) | b;
}

// A closed, consistently oriented surface: every directed edge (a, b) occurs exactly once, and its
// reverse (b, a) exactly once too, so each undirected edge has exactly two triangles with opposite
// orientation. `ids` maps each vertex to an identity (itself, or a shared id for equal positions).
::testing::AssertionResult closedAndConsistent(const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                               const std::vector<std::uint32_t>& ids) {
    std::unordered_map<std::uint64_t, int> directed;
    for (const auto& t : triangles) {
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t a = ids[t[static_cast<std::size_t>(c)]];
            const std::uint32_t b = ids[t[static_cast<std::size_t>((c + 1) % 3)]];
            if (a == b) {
                return ::testing::AssertionFailure() << "a triangle has a degenerate edge";
            }
            ++directed[edgeKey(a, b)];
        }
    }
    for (const auto& [key, count] : directed) {
        const auto a = static_cast<std::uint32_t>(key >> 32);
        const auto b = static_cast<std::uint32_t>(key & 0xffffffffu);
        if (count != 1) {
            return ::testing::AssertionFailure() << "directed edge " << a << "->" << b << " occurs " << count << " times";
        }
        const auto reverse = directed.find(edgeKey(b, a));
        if (reverse == directed.end() || reverse->second != 1) {
            return ::testing::AssertionFailure() << "edge " << a << "->" << b << " has no single opposite edge";
        }
    }
    return ::testing::AssertionSuccess();
}

std::vector<std::uint32_t> identityIds(std::size_t count) {
    std::vector<std::uint32_t> ids(count);
    for (std::size_t i = 0; i < count; ++i) {
        ids[i] = static_cast<std::uint32_t>(i);
    }
    return ids;
}

// One id per distinct position value (exact comparison).
std::vector<std::uint32_t> idsByPosition(const std::vector<glm::vec3>& positions) {
    std::map<std::tuple<float, float, float>, std::uint32_t> seen;
    std::vector<std::uint32_t> ids;
    for (const glm::vec3& p : positions) {
        const auto [it, inserted] = seen.emplace(std::make_tuple(p.x, p.y, p.z), static_cast<std::uint32_t>(seen.size()));
        ids.push_back(it->second);
    }
    return ids;
}

glm::dvec3 toDouble(const glm::vec3& v) {
    return {static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)};
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void expectVecNear(const glm::vec3& actual, const glm::vec3& expected, float tolerance) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

const TriangleSoup* soupAt(const Scene& scene, std::size_t index) {
    if (index >= scene.objects().size()) {
        return nullptr;
    }
    return dynamic_cast<const TriangleSoup*>(scene.objects()[index].get());
}

// A scene file's skeleton around the given objects (and optional extra top-level keys).
std::string sceneWith(const std::string& objects, const std::string& extra = "") {
    return R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]},)" + extra + R"( "objects": [)" + objects + "]}";
}

// A world position of a sceneWith() file in the loaded scene's render space, whose origin is the
// camera's eye (RenderSpace.hpp); exact for the small binary fractions the tests use.
glm::vec3 inRenderSpace(const glm::vec3& world) {
    return world - glm::vec3(0.0f, 0.0f, 5.0f);
}

// The nodes of the soup's wide tree (the one its kernel walks), as bytes: boxes, references and
// counts.
std::vector<unsigned char> wideNodeBytes(const TriangleSoup& soup) {
    const auto bytesOf = [](const auto& nodes) {
        const auto* first = reinterpret_cast<const unsigned char*>(nodes.data());
        return std::vector<unsigned char>(first, first + nodes.size() * sizeof(nodes[0]));
    };
    return treeWidth(soup.isa()) == 8 ? bytesOf(soup.parts().wide.tree.nodes()) : bytesOf(soup.parts().narrow.tree.nodes());
}

// The largest leaf of the soup's wide tree.
std::uint32_t largestLeaf(const TriangleSoup& soup) {
    std::uint32_t largest = 0;
    const auto scan = [&](const auto& tree) {
        largest = std::max(largest, tree.rootCount());
        for (const auto& node : tree.nodes()) {
            for (const std::uint32_t count : node.count) {
                largest = std::max(largest, count);
            }
        }
    };
    scan(soup.parts().narrow.tree);
    scan(soup.parts().wide.tree);
    return largest;
}

glm::vec3 randomUnit(std::mt19937& rng) {
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    for (;;) {
        const glm::vec3 v(gauss(rng), gauss(rng), gauss(rng));
        const float length = glm::length(v);
        if (length > 1e-3f) {
            return v / length;
        }
    }
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// MeshGenerator: icosphere
// ------------------------------------------------------------------------------------------------

TEST(MeshGenerator, IcosphereHas20Times4PowLevelTrianglesAnd10Times4PowLevelPlus2Vertices) {
    for (int level = 0; level <= 5; ++level) {
        const Mesh mesh = makeIcosphere(level, glm::vec3(0.0f), 1.0f, true, 3);
        const std::size_t power = std::size_t(1) << (2 * level);  // 4^level
        EXPECT_EQ(mesh.triangles.size(), 20 * power) << "level " << level;
        // Euler: V - E + F = 2 with E = 3F / 2 gives V = F / 2 + 2 for a closed triangle mesh.
        EXPECT_EQ(mesh.vertexCount(), 10 * power + 2) << "level " << level;
        EXPECT_TRUE(wellFormed(mesh)) << "level " << level;
        EXPECT_TRUE(std::all_of(mesh.materials.begin(), mesh.materials.end(), [](int m) { return m == 3; }));
    }
}

// The counts the scene reader checks against the memory budget are those of the meshes made.
TEST(MeshGenerator, TriangleCountsAreThoseOfTheMeshesMade) {
    for (int level = 0; level <= 4; ++level) {
        EXPECT_EQ(icosphereTriangleCount(level), makeIcosphere(level, glm::vec3(0.0f), 1.0f, true, 0).triangles.size());
    }
    EXPECT_EQ(cubeTriangleCount(), makeCube(glm::vec3(0.0f), glm::vec3(1.0f), 0).triangles.size());
    EXPECT_EQ(gridTriangleCount(3, 5), makeGrid(glm::vec3(0.0f), 1.0f, 1.0f, 3, 5, 0).triangles.size());
    // Off the axis every quad is two triangles; a point on the axis drops the ones without area.
    const std::vector<glm::vec2> ring = {{1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 0}};
    EXPECT_EQ(latheTriangleBound(ring.size(), 7), makeLathe(ring, 7, glm::vec3(0.0f), false, 0).triangles.size());
    const std::vector<glm::vec2> cylinder = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    EXPECT_GE(latheTriangleBound(cylinder.size(), 7), makeLathe(cylinder, 7, glm::vec3(0.0f), false, 0).triangles.size());
}

// Counts and shape only: how long it takes is a benchmark's question (`tessera bench rays` reports
// the load and build of scenes/bench/icosphere7.json), not a test's.
TEST(MeshGenerator, IcosphereLevel7Has327680TrianglesAndIsWellFormed) {
    const Mesh mesh = makeIcosphere(7, glm::vec3(0.0f), 1.0f, false, 0);
    EXPECT_EQ(mesh.triangles.size(), 327680u);
    EXPECT_EQ(mesh.vertexCount(), 163842u);  // each shared midpoint made once: 10 * 4^7 + 2
    EXPECT_TRUE(wellFormed(mesh));
}

TEST(MeshGenerator, IcosphereVerticesLieAtRadiusFromCenter) {
    for (const glm::vec3& center : {glm::vec3(0.0f), glm::vec3(1.0f, -2.0f, 3.0f)}) {
        for (float radius : {0.01f, 1.0f, 2.5f, 100.0f}) {
            for (int level : {0, 2, 4}) {
                const Mesh mesh = makeIcosphere(level, center, radius, false, 0);
                double worst = 0.0;
                for (const glm::vec3& p : mesh.positions) {
                    const double distance = glm::length(toDouble(p) - toDouble(center));
                    worst = std::max(worst, std::fabs(distance / static_cast<double>(radius) - 1.0));
                }
                // Relative 1e-6 (about 8 float ULPs). Positions are rounded to float at the scale of
                // the center's coordinates, though: with coordinates up to 3 (ULP 2.4e-7) and radius
                // 0.01, two ULPs of the center are already 5e-5 of the radius.
                const double centerUlps = 2.0 * 2.4e-7 / static_cast<double>(radius);
                const double tolerance = center == glm::vec3(0.0f) || radius >= 1.0f ? 1e-6 : 1e-6 + centerUlps;
                EXPECT_LE(worst, tolerance) << "center x " << center.x << ", radius " << radius << ", level " << level;
            }
        }
    }
}

TEST(MeshGenerator, IcosphereGeometricNormalsPointOutward) {
    const glm::vec3 center(0.5f, 0.25f, -4.0f);
    for (int level = 0; level <= 4; ++level) {
        const Mesh mesh = makeIcosphere(level, center, 2.0f, false, 0);
        int inward = 0;
        for (const auto& t : mesh.triangles) {
            const glm::vec3 p0 = mesh.positions[t[0]];
            const glm::vec3 p1 = mesh.positions[t[1]];
            const glm::vec3 p2 = mesh.positions[t[2]];
            const glm::vec3 normal = glm::cross(p1 - p0, p2 - p0);
            const glm::vec3 centroid = (p0 + p1 + p2) / 3.0f;
            // Outward and, for a triangle this close to the sphere, nearly radial.
            if (!(glm::dot(glm::normalize(normal), glm::normalize(centroid - center)) > 0.9f)) {
                ++inward;
            }
        }
        EXPECT_EQ(inward, 0) << "level " << level;
    }
}

TEST(MeshGenerator, IcosphereIsClosedWithEveryEdgeSharedByTwoOppositelyWoundTriangles) {
    for (int level = 0; level <= 4; ++level) {
        const Mesh mesh = makeIcosphere(level, glm::vec3(0.0f), 1.0f, false, 0);
        // Shared by index, and no two vertices at the same place (so the index test is the real one).
        EXPECT_TRUE(closedAndConsistent(mesh.triangles, identityIds(mesh.vertexCount()))) << "level " << level;
        const std::vector<std::uint32_t> byPosition = idsByPosition(mesh.positions);
        EXPECT_EQ(*std::max_element(byPosition.begin(), byPosition.end()) + 1u, mesh.vertexCount()) << "level " << level;
    }
}

TEST(MeshGenerator, IcosphereSmoothNormalsAreUnitAndRadial) {
    const glm::vec3 center(-3.0f, 2.0f, 1.0f);
    const float radius = 1.5f;
    const Mesh mesh = makeIcosphere(3, center, radius, true, 0);
    ASSERT_EQ(mesh.normals.size(), mesh.vertexCount());
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        EXPECT_NEAR(glm::length(mesh.normals[v]), 1.0f, 1e-6f);
        const glm::vec3 radial = glm::normalize(mesh.positions[v] - center);
        EXPECT_GT(glm::dot(mesh.normals[v], radial), 1.0f - 1e-6f) << "vertex " << v;
    }
    // Flat: no normals, but the sphere's uvs in [0, 1] at every vertex.
    const Mesh flat = makeIcosphere(3, center, radius, false, 0);
    EXPECT_TRUE(flat.normals.empty());
    ASSERT_EQ(flat.uvs.size(), flat.vertexCount());
    for (const glm::vec2& uv : flat.uvs) {
        EXPECT_GE(uv.x, 0.0f);
        EXPECT_LE(uv.x, 1.0f);
        EXPECT_GE(uv.y, 0.0f);
        EXPECT_LE(uv.y, 1.0f);
    }
}

// ------------------------------------------------------------------------------------------------
// MeshGenerator: cube and grid
// ------------------------------------------------------------------------------------------------

TEST(MeshGenerator, CubeHas12OutwardTrianglesOver24VerticesWithFlatFaceNormals) {
    const glm::vec3 center(1.0f, -2.0f, 0.5f);
    const Mesh mesh = makeCube(center, glm::vec3(2.0f, 4.0f, 1.0f), 7);
    EXPECT_EQ(mesh.triangles.size(), 12u);
    EXPECT_EQ(mesh.vertexCount(), 24u);
    ASSERT_TRUE(wellFormed(mesh));
    ASSERT_EQ(mesh.normals.size(), 24u);
    for (const auto& t : mesh.triangles) {
        const glm::vec3 p0 = mesh.positions[t[0]];
        const glm::vec3 p1 = mesh.positions[t[1]];
        const glm::vec3 p2 = mesh.positions[t[2]];
        const glm::vec3 normal = glm::normalize(glm::cross(p1 - p0, p2 - p0));
        const glm::vec3 centroid = (p0 + p1 + p2) / 3.0f;
        EXPECT_GT(glm::dot(normal, centroid - center), 0.0f);
        // The stored normals are the face's axis, the same as the winding's.
        for (std::uint32_t v : t) {
            expectVecNear(mesh.normals[v], normal, 1e-6f);
        }
    }
    EXPECT_TRUE(std::all_of(mesh.materials.begin(), mesh.materials.end(), [](int m) { return m == 7; }));
}

TEST(MeshGenerator, CubeIsClosedByPosition) {
    // Faces have their own vertices, so edges are matched by position value.
    const Mesh mesh = makeCube(glm::vec3(0.25f, 0.5f, -1.0f), glm::vec3(1.0f, 3.0f, 0.5f), 0);
    const std::vector<std::uint32_t> ids = idsByPosition(mesh.positions);
    EXPECT_EQ(*std::max_element(ids.begin(), ids.end()) + 1u, 8u) << "a box has 8 distinct corners";
    EXPECT_TRUE(closedAndConsistent(mesh.triangles, ids));
}

TEST(MeshGenerator, CubeBoundsAreCenterPlusMinusHalfSize) {
    const glm::vec3 center(1.0f, 2.0f, 3.0f);
    const glm::vec3 size(2.0f, 4.0f, 6.5f);
    const Mesh mesh = makeCube(center, size, 0);
    AABB box;
    for (const glm::vec3& p : mesh.positions) {
        box.grow(p);
    }
    EXPECT_EQ(box.min, center - 0.5f * size);
    EXPECT_EQ(box.max, center + 0.5f * size);
    // Every vertex is a corner: each coordinate at min or max.
    for (const glm::vec3& p : mesh.positions) {
        for (int axis = 0; axis < 3; ++axis) {
            EXPECT_TRUE(p[axis] == box.min[axis] || p[axis] == box.max[axis]);
        }
    }
    const TriangleSoup soup(mesh, TreeSettings{});
    EXPECT_EQ(soup.worldBounds().min, box.min);
    EXPECT_EQ(soup.worldBounds().max, box.max);
}

TEST(MeshGenerator, GridHasTwoTrianglesPerCellFacingUpWithUvCorners) {
    const glm::vec3 center(1.0f, 0.5f, -2.0f);
    const int cellsX = 3;
    const int cellsZ = 5;
    const Mesh mesh = makeGrid(center, 4.0f, 2.0f, cellsX, cellsZ, 2);
    EXPECT_EQ(mesh.triangles.size(), static_cast<std::size_t>(2 * cellsX * cellsZ));
    EXPECT_EQ(mesh.vertexCount(), static_cast<std::size_t>((cellsX + 1) * (cellsZ + 1)));
    ASSERT_TRUE(wellFormed(mesh));
    ASSERT_EQ(mesh.normals.size(), mesh.vertexCount());
    ASSERT_EQ(mesh.uvs.size(), mesh.vertexCount());
    for (const glm::vec3& n : mesh.normals) {
        EXPECT_EQ(n, glm::vec3(0.0f, 1.0f, 0.0f));
    }
    for (const auto& t : mesh.triangles) {
        const glm::vec3 normal =
            glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
        EXPECT_GT(normal.y, 0.0f);
        EXPECT_EQ(normal.x, 0.0f);
        EXPECT_EQ(normal.z, 0.0f);
    }
    AABB box;
    glm::vec2 uvMin(inf);
    glm::vec2 uvMax(-inf);
    bool corner00 = false;
    bool corner11 = false;
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        box.grow(mesh.positions[v]);
        uvMin = glm::min(uvMin, mesh.uvs[v]);
        uvMax = glm::max(uvMax, mesh.uvs[v]);
        corner00 = corner00 || mesh.uvs[v] == glm::vec2(0.0f, 0.0f);
        corner11 = corner11 || mesh.uvs[v] == glm::vec2(1.0f, 1.0f);
    }
    EXPECT_TRUE(corner00);
    EXPECT_TRUE(corner11);
    EXPECT_EQ(uvMin, glm::vec2(0.0f));
    EXPECT_EQ(uvMax, glm::vec2(1.0f));
    EXPECT_EQ(box.min, glm::vec3(-1.0f, 0.5f, -3.0f));
    EXPECT_EQ(box.max, glm::vec3(3.0f, 0.5f, -1.0f));
    // The grid covers its rectangle exactly once.
    EXPECT_NEAR(meshArea(mesh), 8.0f, 1e-5f);
}

// ------------------------------------------------------------------------------------------------
// angleWeightedNormals
// ------------------------------------------------------------------------------------------------

TEST(MeshAngleWeightedNormals, CubeCornerNormalsAreTheHandComputedDiagonals) {
    // The corner of the box [0, 1]^3 at the origin: three right triangles in the planes z = 0,
    // y = 0 and x = 0, wound so that their normals point out of the box (-z, -y, -x).
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const std::vector<std::array<std::uint32_t, 3>> t = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}};
    const std::vector<glm::vec3> n = angleWeightedNormals(p, t);
    ASSERT_EQ(n.size(), 4u);
    const float third = 1.0f / std::sqrt(3.0f);
    const float half = 1.0f / std::sqrt(2.0f);
    // The corner: three 90-degree angles, the diagonal.
    expectVecNear(n[0], {-third, -third, -third}, 1e-6f);
    // (1, 0, 0) has 45 degrees in the z = 0 and y = 0 triangles: between -z and -y.
    expectVecNear(n[1], {0.0f, -half, -half}, 1e-6f);
    expectVecNear(n[2], {-half, 0.0f, -half}, 1e-6f);
    expectVecNear(n[3], {-half, -half, 0.0f}, 1e-6f);
}

TEST(MeshAngleWeightedNormals, FanWeightsEachFaceByItsAngleNotItsAreaAndIgnoresSplits) {
    // At the origin: a 90-degree triangle in z = 0 (normal +z) and a 45-degree one in x = 0 (normal
    // -x), both of area 1/2. Angle weighting gives pi/2 (0,0,1) + pi/4 (-1,0,0) ~ (-1, 0, 2); area
    // or uniform weighting would give (-1, 0, 1).
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 1}, {1, 1, 0}};
    const std::vector<std::array<std::uint32_t, 3>> two = {{0, 1, 2}, {0, 3, 4}};
    const glm::vec3 expected = glm::normalize(glm::vec3(-1.0f, 0.0f, 2.0f));
    expectVecNear(angleWeightedNormals(p, two)[0], expected, 1e-6f);
    // Splitting the 90-degree triangle into two 45-degree ones leaves the normal unchanged.
    const std::vector<std::array<std::uint32_t, 3>> split = {{0, 1, 5}, {0, 5, 2}, {0, 3, 4}};
    expectVecNear(angleWeightedNormals(p, split)[0], expected, 1e-6f);
    // Every normal is unit where a face touches it, and zero where none does (vertex 5 in `two`).
    const std::vector<glm::vec3> n = angleWeightedNormals(p, two);
    for (std::size_t v = 0; v < 5; ++v) {
        EXPECT_NEAR(glm::length(n[v]), 1.0f, 1e-6f) << "vertex " << v;
    }
    EXPECT_EQ(n[5], glm::vec3(0.0f));
}

TEST(MeshAngleWeightedNormals, ZeroAreaTrianglesAddNothingAndLeaveTheirOwnVerticesZeroNotNaN) {
    const std::vector<glm::vec3> p = {
        {0, 0, 0}, {1, 0, 0}, {0, 1, 0},  // a proper triangle, normal +z
        {2, 0, 0}, {-3, 0, 0},            // collinear with 0 and 1 (along x)
        {5, 5, 5},                        // touched only by a triangle that repeats it
        {7, 7, 7},                        // touched by nothing
    };
    const std::vector<std::array<std::uint32_t, 3>> proper = {{0, 1, 2}};
    const std::vector<std::array<std::uint32_t, 3>> withDegenerate = {
        {0, 1, 2}, {0, 3, 4}, {1, 3, 4}, {5, 5, 0}, {5, 5, 5}, {0, 0, 1},
    };
    const std::vector<glm::vec3> reference = angleWeightedNormals(p, proper);
    const std::vector<glm::vec3> n = angleWeightedNormals(p, withDegenerate);
    ASSERT_EQ(n.size(), p.size());
    for (std::size_t v = 0; v < 3; ++v) {
        EXPECT_EQ(n[v], reference[v]) << "vertex " << v;
        expectVecNear(n[v], {0.0f, 0.0f, 1.0f}, 1e-6f);
    }
    for (std::size_t v = 3; v < p.size(); ++v) {
        EXPECT_TRUE(finite(n[v])) << "vertex " << v;
        EXPECT_EQ(n[v], glm::vec3(0.0f)) << "vertex " << v;
    }
}

// ------------------------------------------------------------------------------------------------
// ObjLoader
// ------------------------------------------------------------------------------------------------

TEST(ObjLoader, QuadBecomesTwoTrianglesAndPentagonThreeCoveringTheirArea) {
    TempFolder folder;
    const std::string quad = folder.write("quad.obj",
                                          "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\n"
                                          "f 1 2 3 4\n");
    // A convex pentagon in the plane z = 1: the unit square [0, 2] x [0, 2] with a roof to (1, 3).
    const std::string pentagon = folder.write("pentagon.obj",
                                              "v 0 0 1\nv 2 0 1\nv 2 2 1\nv 1 3 1\nv 0 2 1\n"
                                              "f 1 2 3 4 5\n");
    ObjScene s;
    const Mesh q = s.load(quad);
    EXPECT_EQ(q.triangles.size(), 2u);
    EXPECT_EQ(q.vertexCount(), 4u);
    EXPECT_TRUE(wellFormed(q));
    EXPECT_NEAR(meshArea(q), 2.0f, 1e-6f);
    const Mesh p = s.load(pentagon);
    EXPECT_EQ(p.triangles.size(), 3u);
    EXPECT_EQ(p.vertexCount(), 5u);
    EXPECT_TRUE(wellFormed(p));
    EXPECT_NEAR(meshArea(p), 5.0f, 1e-6f);
    // Triangulation keeps the polygon's winding (counter-clockwise seen from +z).
    for (const Mesh* mesh : {&q, &p}) {
        for (const auto& t : mesh->triangles) {
            const glm::vec3 n = glm::cross(mesh->positions[t[1]] - mesh->positions[t[0]],
                                           mesh->positions[t[2]] - mesh->positions[t[0]]);
            EXPECT_GT(n.z, 0.0f);
        }
    }
    EXPECT_TRUE(s.warnings.empty());
}

TEST(ObjLoader, NegativeRelativeIndicesGiveTheSameMeshAsPositiveOnes) {
    TempFolder folder;
    const std::string vertices = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                 "vn 0 0 1\n";
    const std::string positive = folder.write("positive.obj", vertices + "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n");
    const std::string negative = folder.write("negative.obj", vertices + "f -4/-4/-1 -3/-3/-1 -2/-2/-1\nf -4/-4/-1 -2/-2/-1 -1/-1/-1\n");
    ObjScene s;
    const Mesh a = s.load(positive);
    const Mesh b = s.load(negative);
    ASSERT_TRUE(wellFormed(a));
    ASSERT_TRUE(wellFormed(b));
    EXPECT_EQ(a.triangles.size(), 2u);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.uvs, b.uvs);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.materials, b.materials);
}

TEST(ObjLoader, RelativeIndicesCountFromTheVerticesReadSoFar) {
    // -1 means the latest vertex at the face's line, not the file's last one.
    TempFolder folder;
    const std::string path = folder.write("relative.obj",
                                          "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                                          "v 5 0 0\nv 6 0 0\nv 5 1 0\nf -3 -2 -1\n");
    ObjScene s;
    const Mesh mesh = s.load(path);
    ASSERT_EQ(mesh.triangles.size(), 2u);
    ASSERT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.positions[mesh.triangles[0][0]], glm::vec3(0, 0, 0));
    EXPECT_EQ(mesh.positions[mesh.triangles[1][0]], glm::vec3(5, 0, 0));
}

TEST(ObjLoader, WithoutNormalsOrUvsInTheFileTheMeshHasNone) {
    TempFolder folder;
    const std::string path = folder.write("bare.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n");
    ObjScene s;
    const Mesh mesh = s.load(path);
    EXPECT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.triangles.size(), 2u);
    EXPECT_EQ(mesh.vertexCount(), 4u);  // shared positions stay shared
    EXPECT_TRUE(mesh.normals.empty());
    EXPECT_TRUE(mesh.uvs.empty());
    EXPECT_TRUE(std::all_of(mesh.materials.begin(), mesh.materials.end(),
                            [&](int m) { return m == s.defaultMaterial; }));
    // With smooth, normals appear (and uvs still do not).
    ObjOptions smooth;
    smooth.smooth = true;
    const Mesh smoothMesh = s.load(path, smooth);
    EXPECT_EQ(smoothMesh.normals.size(), smoothMesh.vertexCount());
    EXPECT_TRUE(smoothMesh.uvs.empty());
}

TEST(ObjLoader, SmoothNormalsAreAngleWeightedAndSharedAcrossAUvSeam) {
    // Two triangles folded at 90 degrees along the edge (0,0,0)-(0,1,0); the edge's vertices have a
    // different uv on each side (a seam), so the mesh splits them, but they must keep one normal.
    TempFolder folder;
    const std::string path = folder.write("seam.obj",
                                          "v 0 0 0\nv 0 1 0\nv 1 0 0\nv 0 0 1\n"
                                          "vt 0 0\nvt 0 1\nvt 1 0\nvt 0.5 0\nvt 0.5 1\nvt 0.5 0.5\n"
                                          "f 1/1 3/3 2/2\n"    // in z = 0: (1,0,0) x (0,1,0) = +z
                                          "f 1/4 2/5 4/6\n");  // in x = 0: (0,1,0) x (0,0,1) = +x
    ObjScene s;
    ObjOptions options;
    options.smooth = true;
    const Mesh mesh = s.load(path, options);
    ASSERT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.triangles.size(), 2u);
    EXPECT_EQ(mesh.vertexCount(), 6u);  // the seam splits positions 1 and 2
    ASSERT_EQ(mesh.normals.size(), 6u);
    ASSERT_EQ(mesh.uvs.size(), 6u);
    // The file's positions and triangles, for the reference normals.
    const std::vector<glm::vec3> positions = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
    const std::vector<glm::vec3> reference = angleWeightedNormals(positions, {{0, 2, 1}, {0, 1, 3}});
    int seamVertices = 0;
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        const auto found = std::find(positions.begin(), positions.end(), mesh.positions[v]);
        ASSERT_NE(found, positions.end());
        const auto filePosition = static_cast<std::size_t>(found - positions.begin());
        EXPECT_EQ(mesh.normals[v], reference[filePosition]) << "vertex " << v;
        seamVertices += filePosition <= 1 ? 1 : 0;
    }
    EXPECT_EQ(seamVertices, 4);
    // On the seam the normal blends both faces: +z and +x, 45 degrees each at (0,1,0).
    const float half = 1.0f / std::sqrt(2.0f);
    expectVecNear(reference[1], {half, 0.0f, half}, 1e-6f);
}

TEST(ObjLoader, FileNormalsAreUsedAsGivenAndAZeroOneStaysZero) {
    TempFolder folder;
    const std::string path = folder.write("normals.obj",
                                          "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                          "vn 0 0 2\nvn 0.6 0 0.8\nvn 0 0 0\n"
                                          "f 1//1 2//2 3//3\n");
    for (bool smooth : {false, true}) {
        ObjScene s;
        ObjOptions options;
        options.smooth = smooth;  // file normals win over computed ones
        const Mesh mesh = s.load(path, options);
        ASSERT_TRUE(wellFormed(mesh));
        ASSERT_EQ(mesh.normals.size(), 3u);
        EXPECT_EQ(mesh.normals[mesh.triangles[0][0]], glm::vec3(0.0f, 0.0f, 2.0f)) << "smooth " << smooth;
        EXPECT_EQ(mesh.normals[mesh.triangles[0][1]], glm::vec3(0.6f, 0.0f, 0.8f)) << "smooth " << smooth;
        EXPECT_EQ(mesh.normals[mesh.triangles[0][2]], glm::vec3(0.0f)) << "smooth " << smooth;
    }
}

TEST(ObjLoader, ObjectsGroupsAndUsemtlMapEachFaceToItsSceneMaterial) {
    TempFolder folder;
    folder.write("multi.mtl",
                 "newmtl red\nKd 1 0 0\n"
                 "newmtl green\nKd 0 1 0\n"
                 "newmtl blue\nKd 0 0 1\n");
    const std::string path = folder.write("multi.obj",
                                          "mtllib multi.mtl\n"
                                          "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                          "f 1 2 3\n"                 // 0: before any usemtl
                                          "o first\nusemtl red\nf 1 2 3\nf 2 4 3\n"   // 1, 2
                                          "g second\nusemtl green\nf 1 2 4\n"         // 3
                                          "usemtl blue\nf 1 4 3\n"                    // 4
                                          "o third\nusemtl red\nf 3 2 1\n"            // 5
                                          "usemtl nosuch\nf 1 3 4\n");                // 6: unknown name
    ObjScene s;
    const Mesh mesh = s.load(path);
    ASSERT_TRUE(wellFormed(mesh));
    ASSERT_EQ(mesh.triangles.size(), 7u);
    const int red = s.scene.findMaterial("multi.obj/red");
    const int green = s.scene.findMaterial("multi.obj/green");
    const int blue = s.scene.findMaterial("multi.obj/blue");
    ASSERT_GE(red, 0);
    ASSERT_GE(green, 0);
    ASSERT_GE(blue, 0);
    EXPECT_EQ(s.scene.material(red).diffuse, glm::vec3(1, 0, 0));
    EXPECT_EQ(s.scene.material(green).diffuse, glm::vec3(0, 1, 0));
    EXPECT_EQ(s.scene.material(blue).diffuse, glm::vec3(0, 0, 1));
    const std::vector<int> expected = {s.defaultMaterial, red, red, green, blue, red, s.defaultMaterial};
    EXPECT_EQ(mesh.materials, expected);
    // Each face's corners are the ones it names, in order (object boundaries do not renumber).
    EXPECT_EQ(mesh.positions[mesh.triangles[5][0]], glm::vec3(0, 1, 0));
    EXPECT_EQ(mesh.positions[mesh.triangles[4][1]], glm::vec3(1, 1, 0));
}

TEST(ObjLoader, MtlKeysMapToMaterialFields) {
    TempFolder folder;
    folder.write("m.mtl",
                 "newmtl basic\nKa 0 0 0\nKd 0.2 0.4 0.5\nKs 0.1 0.2 0.3\nNs 50\nNi 1.33\nillum 2\n"
                 "newmtl ambientFull\nKa 0.2 0.4 0.5\nKd 0.2 0.4 0.5\n"
                 "newmtl ambientHalf\nKa 0.1 0.2 0.25\nKd 0.2 0.4 0.5\n"
                 "newmtl dissolve\nKd 0.5 0.5 0.5\nd 0.25\n"
                 "newmtl tr\nKd 0.5 0.5 0.5\nTr 0.25\n"
                 "newmtl mirror3\nKd 0.5 0.5 0.5\nKs 0.3 0.7 0.5\nillum 3\n"
                 "newmtl mirror5\nKd 0.5 0.5 0.5\nKs 0.9 0.2 0.4\nillum 5\n"
                 "newmtl glass4\nKd 0.5 0.5 0.5\nNi 1.5\nillum 4\n"
                 "newmtl glass6\nKd 0.5 0.5 0.5\nNi 1.2\nillum 6\n"
                 "newmtl glass7\nKd 0.5 0.5 0.5\nNi 1.33\nd 1\nillum 7\n"
                 "newmtl glassIndexOne\nKd 0.5 0.5 0.5\nNi 1\nillum 4\n"
                 "newmtl emit\nKd 0.5 0.5 0.5\nKe 1 2 3\n"
                 "newmtl maps\nKd 0.5 0.5 0.5\nmap_Kd tex/diffuse.png\nnorm normal.png\nmap_bump bump.png\n"
                 "map_d alpha.png\nmap_Ks spec.png\n");
    const std::string path = folder.write("m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl basic\nf 1 2 3\n");
    ObjScene s;
    const Mesh mesh = s.load(path);
    ASSERT_TRUE(wellFormed(mesh));
    const auto get = [&](const std::string& name) -> const Material& {
        const int index = s.scene.findMaterial("m.obj/" + name);
        EXPECT_GE(index, 0) << name;
        return s.scene.material(std::max(index, 0));
    };
    const Material& basic = get("basic");
    EXPECT_EQ(basic.name, "m.obj/basic");
    EXPECT_EQ(basic.diffuse, glm::vec3(0.2f, 0.4f, 0.5f));
    EXPECT_EQ(basic.specular, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(basic.shininess, 50.0f);
    EXPECT_FLOAT_EQ(basic.ior, 1.33f);
    EXPECT_EQ(basic.ambient, glm::vec3(0.0f));  // Ka 0: no ambient light
    EXPECT_EQ(basic.reflectivity, 0.0f);
    EXPECT_EQ(basic.transparency, 0.0f);
    EXPECT_EQ(basic.emission, glm::vec3(0.0f));
    EXPECT_EQ(mesh.materials[0], s.scene.findMaterial("m.obj/basic"));

    EXPECT_EQ(get("ambientFull").ambient, glm::vec3(1.0f));  // Ka = Kd: the full ambient light
    expectVecNear(get("ambientHalf").ambient, glm::vec3(0.5f), 1e-6f);

    EXPECT_FLOAT_EQ(get("dissolve").transparency, 0.75f);  // d 0.25
    // tinyobjloader reads Tr as dissolve = 1 - Tr, so Tr 0.25 is d 0.75 and transparency 0.25.
    EXPECT_FLOAT_EQ(get("tr").transparency, 0.25f);
    EXPECT_EQ(get("tr").reflectivity, 0.0f);

    EXPECT_FLOAT_EQ(get("mirror3").reflectivity, 0.7f);  // the largest Ks component
    EXPECT_EQ(get("mirror3").transparency, 0.0f);
    EXPECT_FLOAT_EQ(get("mirror5").reflectivity, 0.9f);

    for (const char* glass : {"glass4", "glass6", "glass7"}) {
        EXPECT_EQ(get(glass).transparency, 1.0f) << glass;
        EXPECT_EQ(get(glass).reflectivity, 0.0f) << glass;
        EXPECT_LE(get(glass).reflectivity + get(glass).transparency, 1.0f) << glass;
    }
    EXPECT_FLOAT_EQ(get("glass4").ior, 1.5f);
    // A glass illum whose index is 1 bends nothing: exporters write it on opaque materials
    // (docs/scene-format.md, "MTL transparency"; every rule is in tests/io/MtlMaterialTest.cpp).
    EXPECT_EQ(get("glassIndexOne").transparency, 0.0f);

    EXPECT_EQ(get("emit").emission, glm::vec3(1.0f, 2.0f, 3.0f));

    const Material& maps = get("maps");
    const auto fileOf = [&](MapSlot slot) { return maps.mapFiles[static_cast<std::size_t>(slot)]; };
    EXPECT_EQ(fileOf(MapSlot::diffuse), "tex/diffuse.png");
    EXPECT_EQ(fileOf(MapSlot::normal), "normal.png");
    EXPECT_EQ(fileOf(MapSlot::bump), "bump.png");
    EXPECT_EQ(fileOf(MapSlot::opacity), "alpha.png");
    EXPECT_EQ(fileOf(MapSlot::specular), "spec.png");
    EXPECT_EQ(maps.texture, nullptr);  // names only: not applied yet
    EXPECT_TRUE(basic.mapFiles[static_cast<std::size_t>(MapSlot::diffuse)].empty());
}

TEST(ObjLoader, MissingMtlWarnsNamingItAndEveryFaceGetsTheDefaultMaterial) {
    TempFolder folder;
    const std::string path = folder.write("lonely.obj",
                                          "mtllib nowhere-to-be-found.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                          "usemtl red\nf 1 2 3\nusemtl green\nf 2 4 3\n");
    ObjScene s;
    const std::size_t materialsBefore = s.scene.materials().size();
    const Mesh mesh = s.load(path);
    ASSERT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.triangles.size(), 2u);
    EXPECT_TRUE(std::all_of(mesh.materials.begin(), mesh.materials.end(),
                            [&](int m) { return m == s.defaultMaterial; }));
    EXPECT_EQ(s.scene.materials().size(), materialsBefore);
    const bool named = std::any_of(s.warnings.begin(), s.warnings.end(), [](const Warning& w) {
        return w.text.find("nowhere-to-be-found.mtl") != std::string::npos;
    });
    EXPECT_TRUE(named) << "warnings: " << texts(s.warnings);
}

TEST(ObjLoader, MaterialOverrideReplacesEveryFacesMaterial) {
    TempFolder folder;
    folder.write("o.mtl", "newmtl red\nKd 1 0 0\nnewmtl green\nKd 0 1 0\n");
    const std::string path = folder.write("o.obj",
                                          "mtllib o.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                          "f 1 2 3\nusemtl red\nf 2 4 3\nusemtl green\nf 1 2 4\n");
    ObjScene s;
    Material chosen;
    chosen.name = "chosen";
    const int override = s.scene.addMaterial(chosen);
    ObjOptions options;
    options.materialOverride = override;
    const Mesh mesh = s.load(path, options);
    ASSERT_TRUE(wellFormed(mesh));
    ASSERT_EQ(mesh.triangles.size(), 3u);
    EXPECT_EQ(mesh.materials, std::vector<int>(3, override));
    // Without the override the same file uses its MTL.
    ObjScene plain;
    const Mesh own = plain.load(path);
    EXPECT_EQ(own.materials[1], plain.scene.findMaterial("o.obj/red"));
    EXPECT_EQ(own.materials[2], plain.scene.findMaterial("o.obj/green"));
}

TEST(ObjLoader, FileWithoutFacesIsABadInputErrorNamingIt) {
    TempFolder folder;
    const std::string path = folder.write("empty.obj", "# only vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    ObjScene s;
    EXPECT_TRUE(throwsBadInput([&] { s.load(path); }, {path, "no triangles"}));
    const std::string nothing = folder.write("nothing.obj", "");
    EXPECT_TRUE(throwsBadInput([&] { s.load(nothing); }, {nothing}));
}

TEST(ObjLoader, MissingFileIsABadInputErrorNamingIt) {
    TempFolder folder;
    const std::string path = folder.file("not-here.obj");
    ObjScene s;
    EXPECT_TRUE(throwsBadInput([&] { s.load(path); }, {path, "no such file"}));
}

TEST(ObjLoader, FolderGivenAsTheObjIsABadInputErrorNamingIt) {
    TempFolder folder;
    fs::create_directories(folder.path() / "looks-like.obj");
    const std::string path = folder.file("looks-like.obj");
    ObjScene s;
    EXPECT_TRUE(throwsBadInput([&] { s.load(path); }, {path, "folder"}));
}

TEST(ObjLoader, OutOfRangeVertexIndexIsABadInputErrorNamingTheFile) {
    TempFolder folder;
    const std::string path = folder.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n");
    ObjScene s;
    EXPECT_TRUE(throwsBadInput([&] { s.load(path); }, {path, "99", "out of range"}));
    // A relative index reaching before the first vertex.
    const std::string before = folder.write("before.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(before); }, {before, "out of range"}));
    // Normal and uv indices are checked too.
    const std::string normal = folder.write("normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//5\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(normal); }, {normal, "normal index"}));
    const std::string uv = folder.write("uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/7\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(uv); }, {uv, "texture coordinate index"}));
}

TEST(ObjLoader, OutOfRangeIndexInAPolygonIsABadInputError) {
    TempFolder folder;
    ObjScene s;
    // A pentagon: tinyobjloader's ear clipping keeps the bad index, and loadObj rejects it.
    const std::string pentagon = folder.write("pentagon.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4 99\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(pentagon); }, {pentagon, "99", "out of range"}));
}

TEST(ObjLoader, OutOfRangeIndexInAQuadIsABadInputError) {
    TempFolder folder;
    ObjScene s;
    const std::string quad = folder.write("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 2 3 99\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(quad); }, {quad, "99", "out of range"}));
}

TEST(ObjLoader, ZeroIndexIsABadInputErrorNamingTheFile) {
    // OBJ indices start at 1. tinyobjloader 2.0.0rc10's fixIndex rejects 0, so ParseFromFile fails
    // with "Failed parse `f' line(e.g. zero value for face index. line 4.)", which loadObj reports as
    // the error's text after the file name.
    TempFolder folder;
    const std::string path = folder.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    ObjScene s;
    EXPECT_TRUE(throwsBadInput([&] { s.load(path); }, {path, "zero"}));
}

TEST(ObjLoader, NonFiniteCoordinateIsABadInputErrorNamingTheFile) {
    // tinyobjloader parses 1e999 as +inf (and 1e39, beyond float, rounds to +inf too).
    TempFolder folder;
    ObjScene s;
    const std::string huge = folder.write("huge.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(huge); }, {huge, "vertex 2", "finite"}));
    const std::string beyondFloat = folder.write("beyond.obj", "v 0 0 0\nv 1 0 0\nv 0 -1e39 0\nf 1 2 3\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(beyondFloat); }, {beyondFloat, "vertex 3", "finite"}));
}

TEST(ObjLoader, NonFiniteFileNormalNeverReachesTheMesh) {
    // loadObj replaces a non-finite file normal by zero (shading then uses the geometric normal);
    // an input error would do as well. What must not happen is an infinite normal in the mesh.
    TempFolder folder;
    ObjScene s;
    const std::string path = folder.write("n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1e999\nvn 0 0 1\nf 1//1 2//2 3//2\n");
    try {
        const Mesh mesh = s.load(path);
        ASSERT_EQ(mesh.normals.size(), mesh.vertexCount());
        for (const glm::vec3& n : mesh.normals) {
            EXPECT_TRUE(finite(n));
        }
        EXPECT_EQ(mesh.normals[mesh.triangles[0][0]], glm::vec3(0.0f));
        EXPECT_EQ(mesh.normals[mesh.triangles[0][1]], glm::vec3(0.0f, 0.0f, 1.0f));
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        EXPECT_NE(std::string(error.what()).find(path), std::string::npos);
    }
}

TEST(ObjLoader, NonFiniteTextureCoordinateIsABadInputError) {
    TempFolder folder;
    ObjScene s;
    const std::string path = folder.write("uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1e999 0\nf 1/1 2/2 3/1\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(path); }, {path, "finite"}));
}

TEST(ObjLoader, LiteralNanOrInfCoordinateIsABadInputError) {
    TempFolder folder;
    ObjScene s;
    const std::string nan = folder.write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(nan); }, {nan, "finite"}));
    const std::string infinite = folder.write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
    EXPECT_TRUE(throwsBadInput([&] { s.load(infinite); }, {infinite, "finite"}));
}

TEST(ObjLoader, EveryLoadedTriangleIndexIsBelowTheVertexCount) {
    // A mix of position-only, position/uv, position//normal and full corners, shared and not.
    TempFolder folder;
    const std::string path = folder.write("mixed.obj",
                                          "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
                                          "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 1 0\n"
                                          "f 1 2 3\nf 1/1 3/2 4/3\nf 1//1 2//2 5//1\nf 2/1/1 3/2/2 5/3/1 4/1/2\n"
                                          "f -5 -4 -1\n");
    ObjScene s;
    ObjOptions options;
    options.smooth = true;
    const Mesh mesh = s.load(path, options);
    EXPECT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.triangles.size(), 6u);
    EXPECT_EQ(mesh.uvs.size(), mesh.vertexCount());
    EXPECT_EQ(mesh.normals.size(), mesh.vertexCount());
    for (const glm::vec3& n : mesh.normals) {
        EXPECT_TRUE(finite(n));
    }
}

// ------------------------------------------------------------------------------------------------
// Mesh objects in scene files
// ------------------------------------------------------------------------------------------------

namespace {

const char* triangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";  // faces +z

}  // namespace

TEST(MeshSceneLoader, MeshFileResolvesRelativeToTheSceneFolder) {
    TempFolder folder;
    folder.write("scenes/models/tri.obj", triangleObj);
    folder.write("up.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    const std::string text =
        sceneWith(R"({"type": "mesh", "file": "models/tri.obj"}, {"type": "mesh", "file": "../up.obj"})");
    const std::string scenePath = folder.write("scenes/scene.json", text);
    const SceneDescription fromFile = loadSceneFile(scenePath);
    EXPECT_EQ(fromFile.scene.objects().size(), 2u);
    EXPECT_EQ(fromFile.scene.triangleCount(), 3u);
    // loadSceneText resolves against the base folder it is given.
    const SceneDescription fromText = loadSceneText(text, "inline.json", folder.file("scenes"));
    EXPECT_EQ(fromText.scene.triangleCount(), 3u);
    // A mesh that is not there: the error names the resolved path.
    const std::string missing = sceneWith(R"({"type": "mesh", "file": "models/missing.obj"})");
    EXPECT_TRUE(throwsBadInput([&] { loadSceneText(missing, "inline.json", folder.file("scenes")); },
                               {(folder.path() / "scenes" / "models" / "missing.obj").string()}));
    // An absolute path is used as it is.
    const std::string absolute = sceneWith(json::object({{"type", "mesh"}, {"file", folder.file("up.obj")}}).dump());
    EXPECT_EQ(loadSceneText(absolute, "inline.json", "/nonexistent-base").scene.triangleCount(), 2u);
}

TEST(MeshSceneLoader, SmoothGivesVertexNormalsAndItsAbsenceFlatTriangles) {
    TempFolder folder;
    folder.write("fold.obj", "v 0 0 0\nv 0 1 0\nv 1 0 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\n");
    const auto normalsOf = [&](const std::string& object) {
        const SceneDescription d = loadSceneText(sceneWith(object), "s.json", folder.path().string());
        const TriangleSoup* soup = soupAt(d.scene, 0);
        EXPECT_NE(soup, nullptr);
        std::vector<glm::vec3> normals;
        for (std::size_t i = 0; soup && i < soup->triangleCount(); ++i) {
            for (const glm::vec3& n : soup->triangle(i).n) {
                normals.push_back(n);
            }
        }
        return normals;
    };
    for (const glm::vec3& n : normalsOf(R"({"type": "mesh", "file": "fold.obj"})")) {
        EXPECT_EQ(n, glm::vec3(0.0f));  // no vertex normals: shading uses the geometric normal
    }
    for (const glm::vec3& n : normalsOf(R"({"type": "mesh", "file": "fold.obj", "smooth": false})")) {
        EXPECT_EQ(n, glm::vec3(0.0f));
    }
    const std::vector<glm::vec3> smooth = normalsOf(R"({"type": "mesh", "file": "fold.obj", "smooth": true})");
    ASSERT_EQ(smooth.size(), 6u);
    for (const glm::vec3& n : smooth) {
        EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
    }
    EXPECT_TRUE(throwsBadInput(
        [&] { loadSceneText(sceneWith(R"({"type": "mesh", "file": "fold.obj", "smooth": 1})"), "s.json",
                            folder.path().string()); },
        {"s.json", "/objects/0/smooth"}));
}

TEST(MeshSceneLoader, CullBackfacesHidesTrianglesSeenFromBehindFromEveryRay) {
    TempFolder folder;
    folder.write("tri.obj", triangleObj);
    const SceneDescription culled = loadSceneText(
        sceneWith(R"({"type": "mesh", "file": "tri.obj", "cull_backfaces": true})"), "s.json", folder.path().string());
    const SceneDescription open = loadSceneText(
        sceneWith(R"({"type": "mesh", "file": "tri.obj", "cull_backfaces": false})"), "s.json", folder.path().string());
    const Ray fromBehind{inRenderSpace({0.25f, 0.25f, -1.0f}), {0.0f, 0.0f, 1.0f}};
    const Ray fromFront{inRenderSpace({0.25f, 0.25f, 1.0f}), {0.0f, 0.0f, -1.0f}};
    SurfaceHit hit;
    EXPECT_FALSE(culled.scene.intersect(fromBehind, inf, hit));
    EXPECT_FALSE(culled.scene.occluded(fromBehind, inf));
    ASSERT_TRUE(open.scene.intersect(fromBehind, inf, hit));
    EXPECT_FLOAT_EQ(hit.t, 1.0f);
    EXPECT_FALSE(hit.frontFace);
    EXPECT_TRUE(open.scene.occluded(fromBehind, inf));
    ASSERT_TRUE(culled.scene.intersect(fromFront, inf, hit));
    EXPECT_FLOAT_EQ(hit.t, 1.0f);
    EXPECT_TRUE(hit.frontFace);
    EXPECT_TRUE(culled.scene.occluded(fromFront, inf));

    // Generated meshes take the key too: from inside an icosphere every ray meets a back face.
    const SceneDescription ball =
        loadSceneText(sceneWith(R"({"type": "icosphere", "subdivisions": 2, "cull_backfaces": true})"), "s.json", "");
    const SceneDescription openBall = loadSceneText(sceneWith(R"({"type": "icosphere", "subdivisions": 2})"), "s.json", "");
    const Ray outward{inRenderSpace({0.0f, 0.0f, 0.0f}), glm::normalize(glm::vec3(0.3f, 0.5f, 0.8f))};
    EXPECT_FALSE(ball.scene.intersect(outward, inf, hit));
    EXPECT_TRUE(openBall.scene.intersect(outward, inf, hit));
    const Ray inward{inRenderSpace({0.0f, 0.0f, 5.0f}), {0.0f, 0.0f, -1.0f}};
    ASSERT_TRUE(ball.scene.intersect(inward, inf, hit));
    EXPECT_NEAR(hit.t, 4.0f, 0.05f);  // the near side, not the far one at 6
}

TEST(MeshSceneLoader, CullBackfacesCullsExactlyTheBackFaceHitsUnderAnyTransform) {
    // Without file normals the winding decides both: a culled scene misses exactly the rays that the
    // open scene reports as arriving at the back (frontFace false), also when the transform mirrors.
    TempFolder folder;
    folder.write("tri.obj", triangleObj);
    const std::vector<std::string> transforms = {
        "", R"(, "transform": {"scale": [-1, 1, 1]})", R"(, "transform": {"rotate": [0, 180, 0]})",
        R"(, "transform": {"rotate": [20, 30, 40], "scale": [2, -0.5, 1], "translate": [0.1, 0.2, 0.3]})"};
    std::mt19937 rng(5u);
    std::uniform_real_distribution<float> coordinate(-0.3f, 0.3f);
    for (const std::string& transform : transforms) {
        const std::string object = R"({"type": "mesh", "file": "tri.obj")" + transform;
        const SceneDescription culled =
            loadSceneText(sceneWith(object + R"(, "cull_backfaces": true})"), "s.json", folder.path().string());
        const SceneDescription open = loadSceneText(sceneWith(object + "}"), "s.json", folder.path().string());
        const AABB box = open.scene.boundedObjectsBounds();
        int front = 0;
        int back = 0;
        for (int i = 0; i < 200; ++i) {
            // From either side of the (transformed) triangle toward a point near its middle.
            const glm::vec3 target = box.center() + glm::vec3(coordinate(rng), coordinate(rng), coordinate(rng)) * 0.3f;
            const glm::vec3 origin = target + 4.0f * randomUnit(rng);
            const Ray ray{origin, glm::normalize(target - origin)};
            SurfaceHit openHit;
            SurfaceHit culledHit;
            if (!open.scene.intersect(ray, inf, openHit)) {
                continue;
            }
            const bool culledFound = culled.scene.intersect(ray, inf, culledHit);
            EXPECT_EQ(culledFound, openHit.frontFace) << transform << ", ray " << i;
            EXPECT_EQ(culled.scene.occluded(ray, inf), openHit.frontFace) << transform << ", ray " << i;
            (openHit.frontFace ? front : back) += 1;
        }
        EXPECT_GT(front, 10) << transform;
        EXPECT_GT(back, 10) << transform;
    }
}

// Objects that name one OBJ file with the same options, in the same space, share one read of it:
// its MTL material is added to the scene once and its warning given once, and each object shares
// one built mesh (one TriangleSoup::Parts), placed by its own transform (or by none). Other options
// read the file again, into a mesh of their own; the memory budget counts each mesh once.
TEST(MeshSceneLoader, ObjectsNamingOneFileShareOneReadOfItAndEachKeepsItsPlace) {
    TempFolder folder;
    folder.write("tri.obj", "mtllib tri.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n");
    folder.write("tri.mtl", "newmtl red\nKd 1 0 0\n");
    const auto redMaterials = [](const Scene& scene) {
        return std::count_if(scene.materials().begin(), scene.materials().end(),
                             [](const Material& m) { return m.name == "tri.obj/red"; });
    };
    const std::string here = R"({"type": "mesh", "file": "tri.obj"})";
    const std::string right = R"({"type": "mesh", "file": "tri.obj", "transform": {"translate": [2, 0, 0]}})";
    const std::string further = R"({"type": "mesh", "file": "./tri.obj", "transform": {"translate": [4, 0, 0]}})";
    const SceneDescription d = loadSceneText(sceneWith(here + ", " + right + ", " + further + ", " + here), "s.json",
                                             folder.path().string());
    ASSERT_EQ(d.scene.objects().size(), 4u);
    EXPECT_EQ(d.scene.triangleCount(), 4u);
    // Two reads: one for the objects in render space (no transform), one for those in their own.
    EXPECT_EQ(redMaterials(d.scene), 2);
    const auto skipped = std::count_if(d.warnings.begin(), d.warnings.end(), [](const Warning& w) {
        return w.text.find("skipped a face") != std::string::npos;
    });
    EXPECT_EQ(skipped, 2) << texts(d.warnings);
    const SceneDescription placed = loadSceneText(sceneWith(right + ", " + further + ", " + right), "s.json",
                                                  folder.path().string());
    EXPECT_EQ(placed.scene.triangleCount(), 3u);
    EXPECT_EQ(redMaterials(placed.scene), 1);
    EXPECT_EQ(placed.warnings.size(), 1u) << texts(placed.warnings);
    for (const float x : {0.0f, 2.0f, 4.0f}) {
        SurfaceHit hit;
        ASSERT_TRUE(d.scene.intersect({inRenderSpace({x + 0.25f, 0.25f, 1.0f}), {0.0f, 0.0f, -1.0f}}, inf, hit)) << x;
        EXPECT_FLOAT_EQ(hit.t, 1.0f);
        EXPECT_EQ(d.scene.material(hit.materialIndex).name, "tri.obj/red");
        // Nothing between the copies: each covers only its own place.
        EXPECT_FALSE(d.scene.occluded({inRenderSpace({x + 1.5f, 0.25f, 1.0f}), {0.0f, 0.0f, -1.0f}}, inf)) << x;
    }

    const SceneDescription twoReads = loadSceneText(
        sceneWith(here + R"(, {"type": "mesh", "file": "tri.obj", "smooth": true})"), "s.json", folder.path().string());
    EXPECT_EQ(redMaterials(twoReads.scene), 2);

    // The objects placed by transforms hold one mesh between them; those in render space another.
    const auto partsOf = [](const Scene& scene, std::size_t i) {
        return &dynamic_cast<const TriangleSoup&>(*scene.objects()[i]).parts();
    };
    EXPECT_EQ(partsOf(placed.scene, 0), partsOf(placed.scene, 1));
    EXPECT_EQ(partsOf(placed.scene, 0), partsOf(placed.scene, 2));
    EXPECT_EQ(partsOf(d.scene, 0), partsOf(d.scene, 3));
    EXPECT_EQ(partsOf(d.scene, 1), partsOf(d.scene, 2));
    EXPECT_NE(partsOf(d.scene, 0), partsOf(d.scene, 1));

    // 200 bytes per triangle (core/Memory.hpp): 300 bytes hold the one triangle the placed objects
    // share, however many there are, but not a second mesh read another way (smooth).
    LoadOptions small;
    small.memoryLimitBytes = 300.0;
    small.reservesImage = false;  // the meshes alone
    const std::string smooth = R"({"type": "mesh", "file": "tri.obj", "smooth": true, "transform": {"scale": 2}})";
    EXPECT_EQ(loadSceneText(sceneWith(right + ", " + further + ", " + right + ", " + further), "s.json",
                            folder.path().string(), small)
                  .scene.triangleCount(),
              4u);
    EXPECT_TRUE(throwsBadInput(
        [&] { loadSceneText(sceneWith(right + ", " + further + ", " + smooth), "s.json", folder.path().string(), small); },
        {"tri.obj: too large for memory: 2 triangles need about 400 B"}));
}

// Sharing one built mesh changes nothing a ray sees: objects that name one OBJ file, each placed by
// its own transform, render bit for bit as the same objects each naming its own copy of the file
// (read and built apart), with uniform sampling (packets) and adaptive sampling (rays one by one).
TEST(MeshSceneLoader, ObjectsSharingAMeshRenderAsObjectsWithCopiesOfIt) {
    TempFolder folder;
    const std::string obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n"
                            "v 0 0 1\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n";
    std::string shared;
    std::string copies;
    for (int i = 0; i < 6; ++i) {
        folder.write("copy" + std::to_string(i) + ".obj", obj);
        const std::string transform = R"(, "transform": {"translate": [)" + std::to_string(i % 3 * 2 - 2) + ", " +
                                      std::to_string(i / 3 * 2 - 1) + R"(, 0], "rotate": [)" + std::to_string(15 * i) +
                                      R"(, 30, 0], "scale": )" + std::to_string(0.5 + 0.1 * i) + "}}";
        const std::string separator = i == 0 ? "" : ", ";
        shared += separator + R"({"type": "mesh", "file": "copy0.obj")" + transform;
        copies += separator + R"({"type": "mesh", "file": "copy)" + std::to_string(i) + R"(.obj")" + transform;
    }
    const std::string light = R"( "lights": [{"position": [0, 3, 6]}], "image": {"width": 48, "height": 32, "spp": 4},)";
    SceneDescription one = loadSceneText(sceneWith(shared, light), "s.json", folder.path().string());
    SceneDescription six = loadSceneText(sceneWith(copies, light), "s.json", folder.path().string());
    ASSERT_EQ(one.scene.objects().size(), 6u);
    const auto partsOf = [](const Scene& scene, std::size_t i) {
        return &dynamic_cast<const TriangleSoup&>(*scene.objects()[i]).parts();
    };
    EXPECT_EQ(partsOf(one.scene, 0), partsOf(one.scene, 5));
    EXPECT_NE(partsOf(six.scene, 0), partsOf(six.scene, 5));
    for (const bool adaptive : {false, true}) {
        one.render.adaptive.on = six.render.adaptive.on = adaptive;
        const RenderResult a = Renderer(one.scene, one.camera, one.render).render();
        const RenderResult b = Renderer(six.scene, six.camera, six.render).render();
        EXPECT_EQ(countDifferentPixels(a.image, b.image), 0u) << "adaptive " << adaptive;
        EXPECT_EQ(a.rays.total(), b.rays.total()) << "adaptive " << adaptive;
        EXPECT_GT(a.rays.shadow, 0u);
    }
}

TEST(MeshSceneLoader, MaterialKeyOverridesTheMtlForTheWholeMesh) {
    TempFolder folder;
    folder.write("m.mtl", "newmtl red\nKd 1 0 0\n");
    folder.write("m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nf 2 4 3\n");
    const std::string materials = R"( "materials": {"blue": {"diffuse": [0, 0, 1]}},)";
    const SceneDescription overridden = loadSceneText(
        sceneWith(R"({"type": "mesh", "file": "m.obj", "material": "blue"})", materials), "s.json", folder.path().string());
    const int blue = overridden.scene.findMaterial("blue");
    ASSERT_GE(blue, 0);
    const TriangleSoup* soup = soupAt(overridden.scene, 0);
    ASSERT_NE(soup, nullptr);
    for (std::size_t i = 0; i < soup->triangleCount(); ++i) {
        EXPECT_EQ(soup->triangle(i).materialIndex, blue);
    }
    SurfaceHit hit;
    ASSERT_TRUE(overridden.scene.intersect({{0.25f, 0.25f, 1.0f}, {0.0f, 0.0f, -1.0f}}, inf, hit));
    EXPECT_EQ(hit.materialIndex, blue);

    const SceneDescription own =
        loadSceneText(sceneWith(R"({"type": "mesh", "file": "m.obj"})", materials), "s.json", folder.path().string());
    ASSERT_TRUE(own.scene.intersect({{0.25f, 0.25f, 1.0f}, {0.0f, 0.0f, -1.0f}}, inf, hit));
    EXPECT_EQ(hit.materialIndex, own.scene.findMaterial("m.obj/red"));
    EXPECT_EQ(own.scene.material(hit.materialIndex).diffuse, glm::vec3(1, 0, 0));

    EXPECT_TRUE(throwsBadInput(
        [&] { loadSceneText(sceneWith(R"({"type": "mesh", "file": "m.obj", "material": "bleu"})", materials),
                            "s.json", folder.path().string()); },
        {"/objects/0/material", "did you mean 'blue'"}));
}

TEST(MeshSceneLoader, IcosphereCubeAndGridTakeTheirKeys) {
    const std::string materials = R"( "materials": {"red": {"diffuse": [1, 0, 0]}},)";
    const SceneDescription d = loadSceneText(
        sceneWith(R"({"type": "icosphere", "center": [1, 2, 3], "radius": 2, "subdivisions": 2, "smooth": false,
                      "material": "red"},
                     {"type": "icosphere", "subdivisions": 1},
                     {"type": "cube", "center": [1, 2, 3], "size": [1, 2, 4]},
                     {"type": "cube", "size": 2, "transform": {"translate": [10, 0, 0]}},
                     {"type": "grid", "center": [0, 1, 0], "size": [2, 4], "cells": [3, 5]},
                     {"type": "grid", "cells": 2})",
                  materials),
        "s.json", "");
    ASSERT_EQ(d.scene.objects().size(), 6u);
    const int red = d.scene.findMaterial("red");
    std::vector<const TriangleSoup*> soups;
    for (std::size_t i = 0; i < 6; ++i) {
        soups.push_back(soupAt(d.scene, i));
        ASSERT_NE(soups.back(), nullptr) << "object " << i;
        EXPECT_STREQ(soups.back()->typeName(), "mesh");
    }
    // Icosphere: 20 * 4^2 triangles; from level 1 on the axis points are vertices, so the bounds
    // are center +- radius.
    EXPECT_EQ(soups[0]->triangleCount(), 320u);
    expectVecNear(soups[0]->worldBounds().min, inRenderSpace({-1.0f, 0.0f, 1.0f}), 1e-5f);
    expectVecNear(soups[0]->worldBounds().max, inRenderSpace({3.0f, 4.0f, 5.0f}), 1e-5f);
    EXPECT_EQ(soups[0]->triangle(0).n[0], glm::vec3(0.0f));  // smooth: false
    EXPECT_EQ(soups[0]->triangle(0).materialIndex, red);
    EXPECT_EQ(soups[1]->triangleCount(), 80u);  // defaults: center 0, radius 1, smooth
    expectVecNear(soups[1]->worldBounds().max, inRenderSpace(glm::vec3(1.0f)), 1e-6f);
    EXPECT_NEAR(glm::length(soups[1]->triangle(0).n[0]), 1.0f, 1e-6f);
    EXPECT_NE(soups[1]->triangle(0).materialIndex, red);
    // Cubes: 12 triangles each, exact bounds; the transform moves the second.
    EXPECT_EQ(soups[2]->triangleCount(), 12u);
    EXPECT_EQ(soups[2]->worldBounds().min, inRenderSpace(glm::vec3(0.5f, 1.0f, 1.0f)));
    EXPECT_EQ(soups[2]->worldBounds().max, inRenderSpace(glm::vec3(1.5f, 3.0f, 5.0f)));
    EXPECT_EQ(soups[3]->triangleCount(), 12u);
    EXPECT_EQ(soups[3]->worldBounds().min, inRenderSpace(glm::vec3(9.0f, -1.0f, -1.0f)));
    EXPECT_EQ(soups[3]->worldBounds().max, inRenderSpace(glm::vec3(11.0f, 1.0f, 1.0f)));
    // Grids: two triangles per cell, flat at center.y, size along x and z.
    EXPECT_EQ(soups[4]->triangleCount(), 30u);
    EXPECT_EQ(soups[4]->worldBounds().min, inRenderSpace(glm::vec3(-1.0f, 1.0f, -2.0f)));
    EXPECT_EQ(soups[4]->worldBounds().max, inRenderSpace(glm::vec3(1.0f, 1.0f, 2.0f)));
    EXPECT_EQ(soups[5]->triangleCount(), 8u);
    EXPECT_EQ(d.scene.triangleCount(), 320u + 80u + 12u + 12u + 30u + 8u);
}

TEST(MeshSceneLoader, BadGeneratorValuesAreBadInputErrorsWithTheJsonPath) {
    struct Case {
        const char* object;
        std::vector<std::string> needles;
    };
    const std::vector<Case> cases = {
        {R"({"type": "icosphere", "subdivisions": 11})", {"/objects/1/subdivisions", "[0, 10]", "11"}},
        {R"({"type": "icosphere", "subdivisions": -1})", {"/objects/1/subdivisions"}},
        {R"({"type": "icosphere", "subdivisions": 2.5})", {"/objects/1/subdivisions", "integer"}},
        {R"({"type": "icosphere", "radius": 0})", {"/objects/1/radius"}},
        {R"({"type": "icosphere", "radius": -2})", {"/objects/1/radius"}},
        {R"({"type": "icosphere", "subdivision": 2})", {"/objects/1/subdivision", "did you mean 'subdivisions'"}},
        {R"({"type": "icosphere", "smooth": "yes"})", {"/objects/1/smooth"}},
        {R"({"type": "grid", "cells": 0})", {"/objects/1/cells"}},
        {R"({"type": "grid", "cells": [2, 1.5]})", {"/objects/1/cells"}},
        {R"({"type": "grid", "cells": [2, 5000]})", {"/objects/1/cells"}},
        {R"({"type": "grid", "size": 0})", {"/objects/1/size"}},
        {R"({"type": "grid", "size": [1, -1]})", {"/objects/1/size"}},
        {R"({"type": "grid", "size": [1, 2, 3]})", {"/objects/1/size"}},
        {R"({"type": "grid", "sise": 2})", {"/objects/1/sise", "did you mean 'size'"}},
        {R"({"type": "cube", "size": 0})", {"/objects/1/size"}},
        {R"({"type": "cube", "size": [1, 0, 1]})", {"/objects/1/size"}},
        {R"({"type": "cube", "radius": 1})", {"/objects/1/radius", "unknown key"}},
        {R"({"type": "mesh", "file": "x.obj", "smoth": true})", {"/objects/1/smoth", "did you mean 'smooth'"}},
        {R"({"type": "mesh", "file": "x.obj", "cull_backface": true})",
         {"/objects/1/cull_backface", "did you mean 'cull_backfaces'"}},
        {R"({"type": "mesh"})", {"/objects/1", "file"}},
        {R"({"type": "mesh", "file": 3})", {"/objects/1/file"}},
        {R"({"type": "icosfere"})", {"/objects/1/type", "did you mean 'icosphere'"}},
    };
    for (const Case& c : cases) {
        const std::string text = sceneWith(std::string(R"({"type": "sphere"}, )") + c.object);
        std::vector<std::string> needles = c.needles;
        needles.push_back("bad.json");
        EXPECT_TRUE(throwsBadInput([&] { loadSceneText(text, "bad.json", "/nonexistent-base"); }, needles)) << c.object;
    }
}

TEST(MeshSceneLoader, LeafSizeAndBvhAndLoadOptionsReachEveryMeshTree) {
    const std::string objects = R"({"type": "icosphere", "subdivisions": 3, "center": [1, 0, 0], "radius": 2},
                                   {"type": "grid", "size": [4, 4], "cells": [6, 6]})";
    const Mesh sphere = makeIcosphere(3, inRenderSpace({1, 0, 0}), 2.0f, true, 0);
    const Mesh grid = makeGrid(inRenderSpace({0, 0, 0}), 4.0f, 4.0f, 6, 6, 0);
    const auto render = [](int leafSize, const char* bvh) {
        return std::string(R"( "render": {"leaf_size": )") + std::to_string(leafSize) + R"(, "bvh": ")" + bvh + R"("},)";
    };
    struct Case {
        int leafSize;
        AABBoxTree::Builder builder;
        std::string extra;
        LoadOptions options;
    };
    // The soup keeps only its wide tree, in which leaf sizes up to the kernel's width W look alike
    // (every binary subtree of at most W triangles becomes one wide leaf), and so do SAH trees of
    // any leaf size on this mesh (splitting its nodes is always cheaper); so the cases that must be
    // told apart are the default SAH tree and midpoint trees of leaf sizes 1 and above W.
    LoadOptions overrideBoth;
    overrideBoth.maxLeafSize = 64;
    overrideBoth.builder = AABBoxTree::Builder::midpoint;
    LoadOptions overrideLeaf;
    overrideLeaf.maxLeafSize = 1;
    const std::vector<Case> cases = {
        {4, AABBoxTree::Builder::sah, "", {}},  // the defaults
        {16, AABBoxTree::Builder::midpoint, render(16, "midpoint"), {}},
        {32, AABBoxTree::Builder::midpoint, render(32, "midpoint"), {}},
        {64, AABBoxTree::Builder::midpoint, render(8, "sah"), overrideBoth},
        {1, AABBoxTree::Builder::midpoint, render(32, "midpoint"), overrideLeaf},
    };
    std::vector<std::vector<unsigned char>> distinct;
    for (const Case& c : cases) {
        const SceneDescription d = loadSceneText(sceneWith(objects, c.extra), "s.json", "", c.options);
        EXPECT_EQ(d.tree.maxLeafSize, c.leafSize);
        EXPECT_EQ(d.tree.builder, c.builder);
        const TreeSettings settings{c.leafSize, c.builder};
        const TriangleSoup sphereReference(sphere, settings);
        const TriangleSoup gridReference(grid, settings);
        const TriangleSoup* loadedSphere = soupAt(d.scene, 0);
        const TriangleSoup* loadedGrid = soupAt(d.scene, 1);
        ASSERT_NE(loadedSphere, nullptr);
        ASSERT_NE(loadedGrid, nullptr);
        EXPECT_EQ(wideNodeBytes(*loadedSphere), wideNodeBytes(sphereReference)) << c.extra;
        EXPECT_EQ(wideNodeBytes(*loadedGrid), wideNodeBytes(gridReference)) << c.extra;
        const auto widest = static_cast<std::uint32_t>(std::max(c.leafSize, treeWidth(loadedSphere->isa())));
        EXPECT_LE(largestLeaf(*loadedSphere), widest) << c.extra;
        EXPECT_LE(largestLeaf(*loadedGrid), widest) << c.extra;
        distinct.push_back(wideNodeBytes(*loadedSphere));
    }
    // The cases build different trees, so the comparisons above tell the settings apart.
    for (std::size_t i = 0; i < distinct.size(); ++i) {
        for (std::size_t j = i + 1; j < distinct.size(); ++j) {
            const bool same = distinct[i] == distinct[j];
            EXPECT_FALSE(same) << "cases " << i << " and " << j << " built the same tree";
        }
    }
    EXPECT_TRUE(throwsBadInput([&] { loadSceneText(sceneWith(objects, render(4, "bogus")), "s.json", ""); },
                               {"s.json", "/render/bvh", "bogus"}));
    EXPECT_TRUE(throwsBadInput([&] { loadSceneText(sceneWith(objects, render(0, "sah")), "s.json", ""); },
                               {"s.json", "/render/leaf_size"}));
    EXPECT_TRUE(throwsBadInput([&] { loadSceneText(sceneWith(objects, R"( "render": {"leaf_sise": 4},)"), "s.json", ""); },
                               {"/render/leaf_sise", "did you mean 'leaf_size'"}));
}

TEST(MeshSceneLoader, BuildSecondsIsFiniteNonNegativeAndCountsMeshTrees) {
    const SceneDescription empty = loadSceneText(sceneWith(""), "s.json", "");
    EXPECT_GE(empty.buildSeconds, 0.0);
    EXPECT_TRUE(std::isfinite(empty.buildSeconds));
    const SceneDescription meshes = loadSceneText(
        sceneWith(R"({"type": "icosphere", "subdivisions": 5}, {"type": "sphere", "center": [3, 0, 0]})"), "s.json", "");
    EXPECT_TRUE(std::isfinite(meshes.buildSeconds));
    // A tree over 20,480 triangles takes a measurable time on any steady clock.
    EXPECT_GT(meshes.buildSeconds, 0.0);
    EXPECT_LT(meshes.buildSeconds, 10.0);
}

TEST(MeshSceneLoader, MissingMtlPutsAWarningNamingItInTheDescription) {
    TempFolder folder;
    folder.write("lonely.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    const SceneDescription d =
        loadSceneText(sceneWith(R"({"type": "mesh", "file": "lonely.obj"})"), "s.json", folder.path().string());
    const bool named = std::any_of(d.warnings.begin(), d.warnings.end(),
                                   [](const Warning& w) { return w.text.find("gone.mtl") != std::string::npos; });
    EXPECT_TRUE(named) << texts(d.warnings);
    // The face still renders, with the scene's plain material.
    SurfaceHit hit;
    ASSERT_TRUE(d.scene.intersect({{0.25f, 0.25f, 1.0f}, {0.0f, 0.0f, -1.0f}}, inf, hit));
    EXPECT_EQ(d.scene.material(hit.materialIndex).name, "");
    // A file with its MTL present gives no warning.
    folder.write("fine.mtl", "newmtl red\nKd 1 0 0\n");
    folder.write("fine.obj", "mtllib fine.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    const SceneDescription fine =
        loadSceneText(sceneWith(R"({"type": "mesh", "file": "fine.obj"})"), "s.json", folder.path().string());
    EXPECT_TRUE(fine.warnings.empty()) << texts(fine.warnings);
}

// ------------------------------------------------------------------------------------------------
// SceneTree: the top-level tree against a scene that tests every object in turn
// ------------------------------------------------------------------------------------------------

namespace {

// ~200 random spheres (a few moved by transforms), 2 planes and 2 transformed icosphere meshes, the
// same for the same seed. Materials: spheres 0..7, planes 8 and 9, meshes 10 and 11.
void populateRandomScene(Scene& scene) {
    std::mt19937 rng(20240611u);
    std::uniform_real_distribution<float> coordinate(-10.0f, 10.0f);
    std::uniform_real_distribution<float> radius(0.1f, 0.9f);
    for (int m = 0; m < 12; ++m) {
        Material material;
        material.name = "m" + std::to_string(m);
        scene.addMaterial(material);
    }
    for (int i = 0; i < 200; ++i) {
        const glm::vec3 center(coordinate(rng), coordinate(rng), coordinate(rng));
        auto sphere = std::make_unique<Sphere>(center, radius(rng));
        sphere->setMaterialIndex(i % 8);
        if (i % 10 == 0) {
            sphere->setTransform(Transform::fromComponents({0.5f, -0.25f, 1.0f}, {10.0f, 20.0f, 30.0f}, glm::vec3(1.5f)));
        }
        scene.addObject(std::move(sphere));
    }
    auto floor = std::make_unique<Plane>(glm::vec3(0.0f, -12.0f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    floor->setMaterialIndex(8);
    scene.addObject(std::move(floor));
    auto wall = std::make_unique<Plane>(glm::vec3(0.0f, 0.0f, -13.0f), glm::normalize(glm::vec3(0.1f, 0.2f, 1.0f)));
    wall->setMaterialIndex(9);
    scene.addObject(std::move(wall));
    auto ball = std::make_unique<TriangleSoup>(makeIcosphere(3, glm::vec3(0.0f), 1.0f, true, 10), TreeSettings{});
    ball->setTransform(Transform::fromComponents({3.0f, 2.0f, -1.0f}, {30.0f, 45.0f, 60.0f}, glm::vec3(2.5f)));
    scene.addObject(std::move(ball));
    auto egg = std::make_unique<TriangleSoup>(makeIcosphere(2, glm::vec3(0.0f), 1.0f, false, 11),
                                              TreeSettings{2, AABBoxTree::Builder::midpoint});
    egg->setTransform(Transform::fromComponents({-4.0f, -3.0f, 2.0f}, {0.0f, 90.0f, 15.0f}, {1.0f, 3.0f, 0.5f}));
    scene.addObject(std::move(egg));
}

}  // namespace

TEST(SceneTree, BuiltSceneFindsExactlyTheHitsOfTheLinearScene) {
    Scene built;
    Scene linear;
    populateRandomScene(built);
    populateRandomScene(linear);
    built.build();
    std::mt19937 rng(7u);
    std::uniform_real_distribution<float> coordinate(-14.0f, 14.0f);
    std::uniform_real_distribution<float> length(0.0f, 30.0f);
    std::vector<int> hitsByMaterial(12, 0);
    int misses = 0;
    int occludedCount = 0;
    const int rays = 6000;
    for (int i = 0; i < rays; ++i) {
        const Ray ray{{coordinate(rng), coordinate(rng), coordinate(rng)}, randomUnit(rng)};
        SurfaceHit a;
        SurfaceHit b;
        const bool foundBuilt = built.intersect(ray, inf, a);
        const bool foundLinear = linear.intersect(ray, inf, b);
        ASSERT_EQ(foundBuilt, foundLinear) << "ray " << i;
        if (foundBuilt) {
            ASSERT_EQ(a.t, b.t) << "ray " << i;
            ASSERT_EQ(a.materialIndex, b.materialIndex) << "ray " << i;
            EXPECT_EQ(a.point, b.point) << "ray " << i;
            EXPECT_EQ(a.shadingNormal, b.shadingNormal) << "ray " << i;
            ++hitsByMaterial[static_cast<std::size_t>(a.materialIndex)];
        } else {
            ++misses;
        }
        const float tMax = length(rng);
        const bool occludedBuilt = built.occluded(ray, tMax);
        ASSERT_EQ(occludedBuilt, linear.occluded(ray, tMax)) << "ray " << i;
        // And occlusion is the closest hit's being nearer than tMax.
        EXPECT_EQ(occludedBuilt, foundBuilt && a.t < tMax) << "ray " << i;
        occludedCount += occludedBuilt ? 1 : 0;
        // A tMax below the closest hit finds nothing in either.
        if (foundBuilt) {
            SurfaceHit c;
            EXPECT_FALSE(built.intersect(ray, a.t, c)) << "ray " << i;
            EXPECT_FALSE(built.occluded(ray, a.t)) << "ray " << i;
        }
    }
    // The rays exercised every kind of object, and both answers.
    for (std::size_t m = 0; m < hitsByMaterial.size(); ++m) {
        EXPECT_GT(hitsByMaterial[m], 0) << "no ray hit material " << m;
    }
    EXPECT_GT(misses, rays / 20);
    EXPECT_GT(occludedCount, rays / 20);
    EXPECT_LT(occludedCount, rays - rays / 20);
}

TEST(SceneTree, TransformedIcosphereHitsLikeOneGeneratedAtTheTransformedPlace) {
    // Instancing: the local icosphere under translate * rotate * uniform scale against the same
    // triangles carried into world space beforehand, and (without rotation) against an icosphere
    // generated at the transformed center and radius.
    const glm::vec3 translate(2.0f, 1.0f, -3.0f);
    const float scale = 1.7f;
    struct Pair {
        glm::vec3 rotate;
        const char* what;
    };
    for (const Pair& pair : {Pair{{30.0f, 45.0f, 60.0f}, "rotated"}, Pair{{0.0f, 0.0f, 0.0f}, "not rotated"}}) {
        const Transform transform = Transform::fromComponents(translate, pair.rotate, glm::vec3(scale));
        const Mesh local = makeIcosphere(3, glm::vec3(0.0f), 1.0f, true, 1);
        TriangleSoup instanced(local, TreeSettings{});
        instanced.setTransform(transform);
        Mesh world;
        if (pair.rotate == glm::vec3(0.0f)) {
            world = makeIcosphere(3, translate, scale, true, 1);
        } else {
            world = local;
            const glm::mat3 linearPart(transform.worldFromLocal());
            for (glm::vec3& p : world.positions) {
                p = transform.pointToWorld(p);
            }
            for (glm::vec3& n : world.normals) {
                n = glm::normalize(linearPart * n);
            }
        }
        const TriangleSoup direct(world, TreeSettings{});
        std::mt19937 rng(99u);
        std::uniform_real_distribution<float> unit01(0.0f, 1.0f);
        int hits = 0;
        double worstT = 0.0;
        for (int i = 0; i < 2000; ++i) {
            // From 8 units away toward a point across the line of sight from the center, at most 0.7
            // radii from it (well inside the silhouette: a level-3 icosphere's faces are within 0.5% of
            // the sphere) or 1.3 radii (well outside it).
            const glm::vec3 origin = translate + 8.0f * randomUnit(rng);
            const glm::vec3 toCenter = glm::normalize(translate - origin);
            glm::vec3 across = randomUnit(rng);
            across = glm::normalize(across - glm::dot(across, toCenter) * toCenter);
            const bool aimInside = i % 4 != 0;
            const float offset = aimInside ? 0.7f * scale * unit01(rng) : 1.3f * scale;
            const Ray ray{origin, glm::normalize(translate + offset * across - origin)};
            SurfaceHit a;
            SurfaceHit b;
            const bool foundInstanced = instanced.intersect(ray, inf, a);
            const bool foundDirect = direct.intersect(ray, inf, b);
            ASSERT_EQ(foundInstanced, aimInside) << pair.what << ", ray " << i;
            ASSERT_EQ(foundDirect, aimInside) << pair.what << ", ray " << i;
            if (!aimInside) {
                continue;
            }
            ++hits;
            const double relative = std::fabs(static_cast<double>(a.t) - static_cast<double>(b.t)) / static_cast<double>(b.t);
            worstT = std::max(worstT, relative);
            // The world ray is carried into local space and back: a few float roundings of numbers
            // about 8, so 1e-5 relative (~20 ULPs) on t and points.
            EXPECT_LT(relative, 1e-5) << pair.what << ", ray " << i;
            EXPECT_LT(glm::length(a.point - b.point), 1e-5f * 8.0f) << pair.what << ", ray " << i;
            EXPECT_GT(glm::dot(a.shadingNormal, b.shadingNormal), 1.0f - 1e-5f) << pair.what << ", ray " << i;
            EXPECT_GT(glm::dot(a.geometricNormal, b.geometricNormal), 1.0f - 1e-4f) << pair.what << ", ray " << i;
            EXPECT_TRUE(a.frontFace);
            EXPECT_TRUE(b.frontFace);
            EXPECT_EQ(a.materialIndex, b.materialIndex);
            EXPECT_EQ(instanced.occluded(ray, a.t * 1.01f), true);
            EXPECT_EQ(instanced.occluded(ray, a.t * 0.99f), false);
        }
        EXPECT_GT(hits, 1000) << pair.what;
        // The instanced soup's world box holds the direct one's.
        const AABB box = instanced.worldBounds();
        const AABB reference = direct.worldBounds();
        for (int axis = 0; axis < 3; ++axis) {
            EXPECT_LE(box.min[axis], reference.min[axis] + 1e-5f) << pair.what;
            EXPECT_GE(box.max[axis], reference.max[axis] - 1e-5f) << pair.what;
        }
        std::ostringstream worst;
        worst << std::scientific << worstT;
        RecordProperty(std::string("worst relative t error, ") + pair.what, worst.str());
    }
}

// ------------------------------------------------------------------------------------------------
// Depth AOV against a brute-force loop over every triangle
// ------------------------------------------------------------------------------------------------

TEST(MeshDepthAov, EveryPixelIsTheMinimumTOverEveryTriangleAndMissesAreInfinite) {
    const SceneDescription d = loadSceneText(
        R"({"camera": {"eye": [0.7, 1.3, 5], "look_at": [0.4, -0.1, 0], "fov": 40},
            "image": {"width": 48, "height": 48, "spp": 1},
            "render": {"leaf_size": 2},
            "objects": [{"type": "icosphere", "subdivisions": 3, "center": [-0.3, 0.1, 0], "radius": 1},
                        {"type": "cube", "center": [1.3, -0.4, 0.6], "size": [1, 0.8, 1.2]},
                        {"type": "cube", "center": [0.5, 0.5, -2.5], "size": 1.5}]})",
        "depth.json", "");
    // World-space triangles of every soup (no transforms, so local is world).
    std::vector<Triangle> triangles;
    for (std::size_t i = 0; i < d.scene.objects().size(); ++i) {
        const TriangleSoup* soup = soupAt(d.scene, i);
        ASSERT_NE(soup, nullptr);
        ASSERT_TRUE(soup->transform().isIdentity());
        for (std::size_t j = 0; j < soup->triangleCount(); ++j) {
            triangles.push_back(soup->triangle(j));
        }
    }
    ASSERT_EQ(triangles.size(), 1280u + 12u + 12u);
    const Renderer renderer(d.scene, d.camera, d.render);
    const RenderResult result = renderer.renderAov(Aov::depth);
    ASSERT_EQ(result.image.width(), 48);
    ASSERT_EQ(result.image.height(), 48);
    const Camera camera(d.camera, 48, 48);  // in render space, as the triangles are
    int hits = 0;
    int mismatches = 0;
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 48; ++x) {
            const Ray ray = camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            float nearest = inf;
            for (const Triangle& t : triangles) {
                float distance = 0.0f;
                float b1 = 0.0f;
                float b2 = 0.0f;
                // The scene's meshes use the default, watertight test.
                if (intersectWatertight(ray, t.p[0], t.p[1], t.p[2], inf, distance, b1, b2)) {
                    nearest = std::min(nearest, distance);
                }
            }
            const glm::vec3 pixel = result.image.at(x, y);
            hits += nearest < inf ? 1 : 0;
            if (!(pixel.x == nearest && pixel.y == nearest && pixel.z == nearest)) {
                ++mismatches;
                ADD_FAILURE() << "pixel (" << x << ", " << y << "): depth " << pixel.x << ", brute force " << nearest;
                if (mismatches > 10) {
                    return;
                }
            }
        }
    }
    // Both answers occur, so the comparison is not vacuous.
    EXPECT_GT(hits, 48 * 48 / 5);
    EXPECT_LT(hits, 48 * 48 - 48 * 48 / 10);
}

// ------------------------------------------------------------------------------------------------
// SharedScenes: third-party OBJ files beside the project
// ------------------------------------------------------------------------------------------------

namespace {

const fs::path sharedScenes = fs::path(TESSERA_SOURCE_DIR) / ".." / "shared" / "scenes";

// Triangles a fan triangulation makes from the file's faces: k - 2 for each "f" line of k corners.
std::size_t countFaceTriangles(const fs::path& path) {
    std::ifstream in(path);
    std::size_t triangles = 0;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string keyword;
        if (!(words >> keyword) || keyword != "f") {
            continue;
        }
        std::size_t corners = 0;
        std::string corner;
        while (words >> corner) {
            ++corners;
        }
        if (corners >= 3) {
            triangles += corners - 2;
        }
    }
    return triangles;
}

// Loads the OBJ and checks its triangle count against the file's faces, then renders it small from
// a scene file naming it by absolute path, with a camera framing its bounds and one point light.
void loadAndRenderSharedObj(const std::string& relative, int side) {
    const fs::path path = sharedScenes / relative;
    if (!fs::exists(sharedScenes)) {
        GTEST_SKIP() << sharedScenes << " is absent (a fresh clone has no third-party scenes)";
    }
    ASSERT_TRUE(fs::exists(path)) << path;
    ObjScene s;
    const Mesh mesh = s.load(path.string());
    ASSERT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.triangles.size(), countFaceTriangles(path)) << path;
    const TriangleSoup soup(mesh, TreeSettings{});
    const AABB bounds = soup.worldBounds();
    ASSERT_TRUE(bounds.bounded());
    const glm::vec3 center = bounds.center();
    const float radius = 0.5f * glm::length(bounds.extent());
    ASSERT_GT(radius, 0.0f);

    // The bounding sphere fills a 40-degree field of view from 1 / sin(20 degrees) = 2.9 radii.
    const glm::vec3 eye = center + radius * 2.9f * glm::normalize(glm::vec3(0.35f, 0.3f, 1.0f));
    const glm::vec3 light = eye + radius * glm::vec3(0.5f, 1.0f, 0.2f);
    const auto array = [](const glm::vec3& v) {
        return json::array({static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)});
    };
    const json scene = {
        {"camera", {{"eye", array(eye)}, {"look_at", array(center)}, {"fov", 40}}},
        {"image", {{"width", side}, {"height", side}, {"spp", 1}}},
        {"render", {{"max_depth", 3}}},
        {"lights", json::array({{{"position", array(light)}, {"intensity", 10.0 * static_cast<double>(radius * radius)}}})},
        {"objects", json::array({{{"type", "mesh"}, {"file", fs::absolute(path).string()}, {"smooth", true}}})},
    };
    TempFolder folder;
    const std::string scenePath = folder.write("scene.json", scene.dump(2));
    const SceneDescription d = loadSceneFile(scenePath);
    EXPECT_EQ(d.scene.triangleCount(), mesh.triangles.size());
    const Renderer renderer(d.scene, d.camera, d.render);
    const RenderResult result = renderer.render();
    EXPECT_EQ(result.nanPixels, 0u);
    int nonFinite = 0;
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            nonFinite += finite(result.image.at(x, y)) ? 0 : 1;
        }
    }
    EXPECT_EQ(nonFinite, 0);
    // The camera frames the model: a good part of the image sees it.
    const RenderResult depth = renderer.renderAov(Aov::depth);
    int covered = 0;
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            covered += std::isfinite(depth.image.at(x, y).x) ? 1 : 0;
        }
    }
    EXPECT_GT(covered, side * side / 10) << path;
}

}  // namespace

TEST(SharedScenes, CornellBoxOriginalHasTheTrianglesOfItsFacesAndRendersFinite) {
    loadAndRenderSharedObj("cornell-box/CornellBox-Original.obj", 40);
}

TEST(SharedScenes, CornellBoxSphereHasTheTrianglesOfItsFacesAndRendersFinite) {
    loadAndRenderSharedObj("cornell-box/CornellBox-Sphere.obj", 40);
}

TEST(SharedScenes, CornellBoxWaterHasTheTrianglesOfItsFacesAndRendersFinite) {
    loadAndRenderSharedObj("cornell-box/CornellBox-Water.obj", 40);
}

// The original Cornell box lit by one point light just below its ceiling, with no ambient light: at
// known points of the floor (y = 0) and of the back wall (z = -1.04), both exactly planar in the
// file, the radiance is the Lambert term of the MTL's Kd (0.725, 0.71, 0.68; Ks is 0) under the
// light. The points were chosen so that neither the boxes nor the light's quad come within 0.05 of
// the line to the light or to the eye. The ceiling is behind the light as seen from each point, so
// a shadow ray that ignored the light's distance would leave them all black. The light quad's own
// emission (Ke, an area light) is turned off, so that the point light is all there is.
TEST(SharedScenes, CornellBoxOriginalHasTheAnalyticRadianceAtKnownPointsOfTheFloorAndBackWall) {
    const fs::path path = sharedScenes / "cornell-box/CornellBox-Original.obj";
    if (!fs::exists(sharedScenes)) {
        GTEST_SKIP() << sharedScenes << " is absent (a fresh clone has no third-party scenes)";
    }
    ASSERT_TRUE(fs::exists(path)) << path;
    const glm::dvec3 eye(0.0, 1.0, 3.4);
    const glm::dvec3 light(0.0, 1.9, 0.0);
    const double intensity = 2.0;
    const json scene = {
        {"camera", {{"eye", {eye.x, eye.y, eye.z}}, {"look_at", {0, 1, 0}}, {"fov", 40}}},
        {"image", {{"width", 16}, {"height", 16}, {"spp", 1}}},
        {"render", {{"max_depth", 3}, {"ambient", 0}, {"background", 0}}},
        {"lights", json::array({{{"position", {light.x, light.y, light.z}}, {"intensity", intensity}}})},
        {"objects", json::array({{{"type", "mesh"}, {"file", fs::absolute(path).string()}}})},
        {"effects", {{"area_lights", false}}},
    };
    TempFolder folder;
    const SceneDescription d = loadSceneFile(folder.write("scene.json", scene.dump(2)));
    const Renderer renderer(d.scene, d.camera, d.render, analyzeEffects(d.scene, d.render, d.effects));
    const glm::dvec3 white(0.725, 0.71, 0.68);
    struct Known {
        glm::dvec3 point;
        glm::dvec3 normal;
    };
    const Known known[] = {{{-0.6, 0.0, 0.7}, {0, 1, 0}},
                           {{-0.3, 0.0, 0.9}, {0, 1, 0}},
                           {{0.5, 1.0, -1.04}, {0, 0, 1}},
                           {{-0.8, 1.5, -1.04}, {0, 0, 1}}};
    for (const Known& k : known) {
        SCOPED_TRACE(::testing::Message() << "point " << k.point.x << ", " << k.point.y << ", " << k.point.z);
        const glm::dvec3 toLight = light - k.point;
        const double distanceSquared = glm::dot(toLight, toLight);
        const glm::dvec3 expected = white * (intensity * glm::dot(k.normal, toLight) / std::sqrt(distanceSquared) / distanceSquared);
        // The scene is in render space: the eye is at its origin.
        const Ray ray{glm::vec3(0.0f), glm::vec3(glm::normalize(k.point - eye))};
        RayCounters rays;
        const glm::vec3 radiance = renderer.radiance(ray, 0, rays);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(radiance[c], expected[c], 1e-4 * expected[c]) << "channel " << c;
        }
        EXPECT_EQ(rays.shadow, 1u);
    }
}

TEST(SharedScenes, BunnyLowresHasTheTrianglesOfItsFacesAndRendersFinite) {
    loadAndRenderSharedObj("bunny/bunny-lowres.obj", 40);
}

TEST(SharedScenes, StanfordBunnyHasTheTrianglesOfItsFacesAndRendersFinite) {
    loadAndRenderSharedObj("bunny/stanford-bunny.obj", 32);
}

TEST(SharedScenes, TeapotHasTheTrianglesOfItsFacesAndRendersFinite) {
    loadAndRenderSharedObj("teapot/teapot.obj", 40);
}

// ------------------------------------------------------------------------------------------------
// MeshGenerator: lathe
// ------------------------------------------------------------------------------------------------

TEST(MeshGenerator, LatheOfAClosedCylinderProfileIsClosedOutwardAndSkipsZeroAreaTriangles) {
    const glm::vec3 center(0.5f, -1.0f, 2.0f);
    const int segments = 24;
    const Mesh mesh = makeLathe({{0.0f, 0.0f}, {0.3f, 0.0f}, {0.3f, 1.7f}, {0.0f, 1.7f}}, segments, center, true, 3);
    ASSERT_TRUE(wellFormed(mesh));
    // Two caps of `segments` triangles (the fans around the axis) and a side of 2 * segments.
    EXPECT_EQ(mesh.triangles.size(), static_cast<std::size_t>(4 * segments));
    EXPECT_EQ(mesh.vertexCount(), static_cast<std::size_t>(2 + 2 * segments));
    EXPECT_TRUE(closedAndConsistent(mesh.triangles, idsByPosition(mesh.positions)));
    const glm::vec3 middle = center + glm::vec3(0.0f, 0.85f, 0.0f);
    for (const auto& t : mesh.triangles) {
        const glm::vec3 p0 = mesh.positions[t[0]];
        const glm::vec3 p1 = mesh.positions[t[1]];
        const glm::vec3 p2 = mesh.positions[t[2]];
        const glm::vec3 normal = glm::cross(p1 - p0, p2 - p0);
        EXPECT_GT(glm::length(normal), 0.0f);
        EXPECT_GT(glm::dot(normal, (p0 + p1 + p2) / 3.0f - middle), 0.0f) << "winding points outward";
    }
    EXPECT_EQ(mesh.normals.size(), mesh.vertexCount());
    EXPECT_TRUE(std::all_of(mesh.materials.begin(), mesh.materials.end(), [](int m) { return m == 3; }));
}

TEST(MeshGenerator, LatheOfACircleIsAClosedTorus) {
    std::vector<glm::vec2> circle;
    const int steps = 12;
    for (int i = 0; i < steps; ++i) {
        const float angle = glm::two_pi<float>() * static_cast<float>(i) / static_cast<float>(steps);
        circle.push_back({1.0f + 0.25f * std::cos(angle), 0.25f * std::sin(angle)});
    }
    circle.push_back(circle.front());
    const Mesh mesh = makeLathe(circle, 16, glm::vec3(0.0f), false, 0);
    ASSERT_TRUE(wellFormed(mesh));
    EXPECT_EQ(mesh.triangles.size(), static_cast<std::size_t>(2 * steps * 16));
    EXPECT_EQ(mesh.vertexCount(), static_cast<std::size_t>(steps * 16)) << "the closing ring is shared";
    EXPECT_TRUE(closedAndConsistent(mesh.triangles, idsByPosition(mesh.positions)));
    EXPECT_TRUE(mesh.normals.empty());
}

TEST(SceneLoaderLathe, ABadProfileNamesItsPlace) {
    const auto message = [](const std::string& objects) {
        const std::string text = R"({"camera": {"eye": [0, 0, 3], "look_at": [0, 0, 0]}, "objects": [)" + objects + "]}";
        try {
            loadSceneText(text, "lathe.json", "");
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            return std::string(error.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(R"({"type": "lathe"})").find("missing key 'profile'"), std::string::npos);
    EXPECT_NE(message(R"({"type": "lathe", "profile": [[0, 0]]})").find("/objects/0/profile"), std::string::npos);
    EXPECT_NE(message(R"({"type": "lathe", "profile": [[0, 0], [-1, 1]]})").find("/objects/0/profile/1/0"),
              std::string::npos);
    EXPECT_NE(message(R"({"type": "lathe", "profile": [[0, 0], [1, 0]], "segments": 2})").find("/objects/0/segments"),
              std::string::npos);
    const SceneDescription good = loadSceneText(
        R"({"camera": {"eye": [0, 0, 3], "look_at": [0, 0, 0]},
            "objects": [{"type": "lathe", "profile": [[0, 0], [1, 0], [1, 1], [0, 1]], "segments": 8}]})",
        "lathe.json", "");
    EXPECT_EQ(good.scene.triangleCount(), 32u);
}
