// The mesh cache (io/MeshCache.hpp): a second load of an unchanged OBJ reads its triangles and
// trees from the cache and gives exactly what a first load gives; a changed OBJ or MTL, another
// eye or other options miss; a damaged entry is never trusted. Every test has its own cache
// folder, empty at its start.

#include "support/TesseraProcess.hpp"

#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/MeshCache.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace tessera;
using tessera::testing::readText;
using tessera::testing::RunResult;
using tessera::testing::runTessera;
using tessera::testing::runTesseraUnder;
using tessera::testing::TempFolder;
using tessera::testing::writeText;
namespace fs = std::filesystem;

namespace {

// A bumpy sphere of latitude-longitude quads with uvs, normals and two MTL materials (the upper
// half red, the lower glass), so that every array of a soup has content.
std::string sphereObj(int rings, int segments, float bump) {
    std::string text = "mtllib sphere.mtl\n";
    char line[160];
    for (int r = 0; r <= rings; ++r) {
        const float theta = 3.14159265f * static_cast<float>(r) / static_cast<float>(rings);
        for (int s = 0; s < segments; ++s) {
            const float phi = 6.2831853f * static_cast<float>(s) / static_cast<float>(segments);
            const float radius = 1.0f + bump * std::sin(5.0f * phi) * std::sin(3.0f * theta);
            const float x = radius * std::sin(theta) * std::cos(phi);
            const float y = radius * std::cos(theta);
            const float z = radius * std::sin(theta) * std::sin(phi);
            std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\nvt %.6f %.6f\nvn %.6f %.6f %.6f\n", x, y, z,
                          static_cast<float>(s) / static_cast<float>(segments),
                          static_cast<float>(r) / static_cast<float>(rings), x, y, z);
            text += line;
        }
    }
    const auto vertex = [&](int r, int s) { return r * segments + (s % segments) + 1; };
    for (int r = 0; r < rings; ++r) {
        text += r == 0 ? "usemtl red\n" : r == rings / 2 ? "usemtl glass\n" : "";
        for (int s = 0; s < segments; ++s) {
            const int a = vertex(r, s);
            const int b = vertex(r + 1, s);
            const int c = vertex(r + 1, s + 1);
            const int d = vertex(r, s + 1);
            std::snprintf(line, sizeof line, "f %d/%d/%d %d/%d/%d %d/%d/%d %d/%d/%d\n", a, a, a, b, b, b, c, c, c, d, d, d);
            text += line;
        }
    }
    return text;
}

const char* sphereMtl = "newmtl red\nKd 0.8 0.1 0.1\nKs 0.2 0.2 0.2\nNs 20\n"
                        "newmtl glass\nKd 0 0 0\nillum 7\nNi 1.5\nTf 0.9 0.95 1\n";

// A scene of the sphere, with `extraMaterials` scene materials declared first (so that the
// sphere's MTL materials get other scene indices), seen from `eye`.
std::string sceneText(const std::string& objectKeys = "", const std::string& eye = "[0.3, 0.4, 3]",
                      int extraMaterials = 0) {
    std::string materials;
    for (int i = 0; i < extraMaterials; ++i) {
        materials += std::string(i > 0 ? ", " : "") + "\"extra" + std::to_string(i) + "\": {\"diffuse\": 0.5}";
    }
    return "{\"camera\": {\"eye\": " + eye + ", \"look_at\": [0, 0, 0], \"fov\": 50},\n"
           "\"image\": {\"width\": 48, \"height\": 36, \"spp\": 1},\n"
           "\"materials\": {" + materials + "},\n"
           "\"lights\": [{\"position\": [2, 3, 4], \"intensity\": 20}],\n"
           "\"objects\": [{\"type\": \"sphere\", \"center\": [0, -3, 0], \"radius\": 0.5},\n"
           "  {\"type\": \"mesh\", \"file\": \"sphere.obj\"" + objectKeys + "}]}";
}

// A folder with the sphere's OBJ, MTL and a scene, and a cache folder beside them.
struct CacheFixture {
    TempFolder folder;
    fs::path obj = folder.work() / "sphere.obj";
    fs::path mtl = folder.work() / "sphere.mtl";
    fs::path scene = folder.work() / "scene.json";
    fs::path cache = folder.cacheHome() / "tessera";

    explicit CacheFixture(const std::string& scenes = sceneText()) {
        writeText(obj, sphereObj(12, 16, 0.05f));
        writeText(mtl, sphereMtl);
        writeText(scene, scenes);
    }
    SceneDescription load(bool cached = true) const {
        LoadOptions options;
        options.meshCacheFolder = cached ? cache.string() : "";
        return loadSceneFile(scene.string(), options);
    }
    std::vector<fs::path> entries() const {
        std::vector<fs::path> found;
        if (fs::exists(cache)) {
            for (const auto& entry : fs::directory_iterator(cache)) {
                found.push_back(entry.path());
            }
        }
        return found;
    }
};

const TriangleSoup& soupOf(const SceneDescription& description) {
    for (const auto& object : description.scene.objects()) {
        if (const auto* soup = dynamic_cast<const TriangleSoup*>(object.get())) {
            return *soup;
        }
    }
    throw std::runtime_error("the scene has no mesh");
}

template <class Array>
::testing::AssertionResult sameBytes(const Array& a, const Array& b, const char* what) {
    if (a.size() != b.size()) {
        return ::testing::AssertionFailure() << what << ": " << a.size() << " against " << b.size() << " elements";
    }
    if (!a.empty() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) != 0) {
        return ::testing::AssertionFailure() << what << ": the bytes differ";
    }
    return ::testing::AssertionSuccess();
}

// Every array of two soups is the same, byte for byte: triangles in tree order with their vertices
// and materials, vertex normals and uvs, and the wide trees with their corner rows.
void expectSameSoup(const TriangleSoup& a, const TriangleSoup& b) {
    const TriangleSoup::Parts& p = a.parts();
    const TriangleSoup::Parts& q = b.parts();
    EXPECT_TRUE(sameBytes(p.shading, q.shading, "shading records"));
    EXPECT_TRUE(sameBytes(p.vertexNormals, q.vertexNormals, "vertex normals"));
    EXPECT_TRUE(sameBytes(p.vertexUvs, q.vertexUvs, "vertex uvs"));
    EXPECT_TRUE(sameBytes(p.narrow.tree.nodes(), q.narrow.tree.nodes(), "4-wide tree"));
    EXPECT_TRUE(sameBytes(p.narrow.corners, q.narrow.corners, "corners for 4 lanes"));
    EXPECT_TRUE(sameBytes(p.narrow.leafFirstTriangle, q.narrow.leafFirstTriangle, "leaves of the 4-wide tree"));
    EXPECT_TRUE(sameBytes(p.wide.tree.nodes(), q.wide.tree.nodes(), "8-wide tree"));
    EXPECT_TRUE(sameBytes(p.wide.corners, q.wide.corners, "corners for 8 lanes"));
    EXPECT_TRUE(sameBytes(p.wide.leafFirstTriangle, q.wide.leafFirstTriangle, "leaves of the 8-wide tree"));
    EXPECT_EQ(a.isa(), b.isa());
    EXPECT_EQ(p.wide.tree.rootReference(), q.wide.tree.rootReference());
    EXPECT_EQ(p.narrow.tree.rootReference(), q.narrow.tree.rootReference());
    EXPECT_EQ(p.wide.tree.rootCount(), q.wide.tree.rootCount());
    EXPECT_EQ(p.narrow.tree.rootCount(), q.narrow.tree.rootCount());
}

// The names of the materials of the mesh's triangles, in tree order: what the scene's indices mean.
std::vector<std::string> triangleMaterialNames(const SceneDescription& description) {
    const TriangleSoup& soup = soupOf(description);
    std::vector<std::string> names;
    for (std::size_t i = 0; i < soup.triangleCount(); ++i) {
        names.push_back(description.scene.material(soup.triangleMaterial(i)).name);
    }
    return names;
}

Image render(const SceneDescription& description) {
    const Renderer renderer(description.scene, description.camera, description.render);
    return renderer.render().image;
}

::testing::AssertionResult sameImage(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) {
        return ::testing::AssertionFailure() << "sizes differ";
    }
    for (int y = 0; y < a.height(); ++y) {
        for (int x = 0; x < a.width(); ++x) {
            if (std::memcmp(&a.at(x, y), &b.at(x, y), sizeof(glm::vec3)) != 0) {
                return ::testing::AssertionFailure() << "pixel (" << x << ", " << y << ") differs";
            }
        }
    }
    return ::testing::AssertionSuccess();
}

bool anyNoteHas(const SceneDescription& description, const std::string& text) {
    for (const std::string& note : description.notes) {
        if (note.find(text) != std::string::npos) {
            return true;
        }
    }
    return false;
}

std::string notes(const SceneDescription& description) {
    std::string all;
    for (const std::string& note : description.notes) {
        all += note + "\n";
    }
    return all;
}

// The entry as it is, then as `damage` leaves it; a load after the damage must miss, say why, give
// the first load's mesh, and write the entry anew, so that the next load hits.
template <class Damage>
void expectDamageIsNeverTrusted(Damage&& damage, const std::string& why) {
    CacheFixture f;
    const SceneDescription first = f.load();
    ASSERT_EQ(f.entries().size(), 1u) << notes(first);
    damage(f.entries().front());
    const SceneDescription damaged = f.load();
    EXPECT_TRUE(anyNoteHas(damaged, why)) << notes(damaged);
    EXPECT_FALSE(anyNoteHas(damaged, "read sphere.obj")) << notes(damaged);
    expectSameSoup(soupOf(first), soupOf(damaged));
    const SceneDescription again = f.load();
    EXPECT_TRUE(anyNoteHas(again, "read sphere.obj")) << notes(again);
}

}  // namespace

TEST(MeshCache, ASecondLoadReadsTheCacheAndGivesTheSameTrianglesTreesMaterialsAndImage) {
    CacheFixture f;
    const SceneDescription uncached = f.load(false);
    EXPECT_TRUE(f.entries().empty());
    const SceneDescription first = f.load();
    EXPECT_TRUE(anyNoteHas(first, "no entry for sphere.obj")) << notes(first);
    EXPECT_TRUE(anyNoteHas(first, "wrote sphere.obj")) << notes(first);
    ASSERT_EQ(f.entries().size(), 1u);
    const SceneDescription second = f.load();
    EXPECT_TRUE(anyNoteHas(second, "read sphere.obj")) << notes(second);
    for (const SceneDescription* load : {&first, &second}) {
        expectSameSoup(soupOf(uncached), soupOf(*load));
        EXPECT_EQ(triangleMaterialNames(*load), triangleMaterialNames(uncached));
        ASSERT_EQ(load->scene.materials().size(), uncached.scene.materials().size());
        for (std::size_t i = 0; i < uncached.scene.materials().size(); ++i) {
            const Material& a = uncached.scene.materials()[i];
            const Material& b = load->scene.materials()[i];
            EXPECT_EQ(a.name, b.name);
            EXPECT_EQ(a.transparency, b.transparency);
            EXPECT_EQ(a.transmissionFilter, b.transmissionFilter);
            EXPECT_EQ(a.diffuse, b.diffuse);
        }
        EXPECT_EQ(load->scene.triangleCount(), uncached.scene.triangleCount());
    }
    EXPECT_TRUE(sameImage(render(uncached), render(second)));
}

TEST(MeshCache, TheTrianglesMaterialsAreTheSceneFilesOwnWhateverItDeclaresBeforeTheMesh) {
    // The cache keeps the OBJ's own material numbers: a scene that declares materials of its own
    // first gives the MTL's materials other scene indices, and the cached mesh must follow them.
    CacheFixture f;
    static_cast<void>(f.load());
    writeText(f.scene, sceneText("", "[0.3, 0.4, 3]", 3));
    const SceneDescription cached = f.load();
    EXPECT_TRUE(anyNoteHas(cached, "read sphere.obj")) << notes(cached);
    const SceneDescription uncached = f.load(false);
    EXPECT_EQ(triangleMaterialNames(cached), triangleMaterialNames(uncached));
    EXPECT_TRUE(sameImage(render(uncached), render(cached)));
    // A material key gives every triangle that material, from an entry of its own.
    writeText(f.scene, sceneText(", \"material\": \"extra1\"", "[0.3, 0.4, 3]", 3));
    static_cast<void>(f.load());
    const SceneDescription overridden = f.load();
    EXPECT_TRUE(anyNoteHas(overridden, "read sphere.obj")) << notes(overridden);
    for (const std::string& name : triangleMaterialNames(overridden)) {
        ASSERT_EQ(name, "extra1");
    }
}

TEST(MeshCache, ATouchedOrCopiedObjWithTheSameBytesHits) {
    // The entry is keyed by the OBJ's content: a new modification time alone is no change.
    CacheFixture f;
    const SceneDescription first = f.load();
    fs::last_write_time(f.obj, fs::last_write_time(f.obj) + std::chrono::seconds(2));
    const SceneDescription touched = f.load();
    EXPECT_TRUE(anyNoteHas(touched, "read sphere.obj")) << notes(touched);
    expectSameSoup(soupOf(first), soupOf(touched));
    // Nor is a copy written anew over it (another inode, another time).
    const std::string bytes = readText(f.obj);
    fs::remove(f.obj);
    writeText(f.obj, bytes);
    const SceneDescription copied = f.load();
    EXPECT_TRUE(anyNoteHas(copied, "read sphere.obj")) << notes(copied);
    expectSameSoup(soupOf(first), soupOf(copied));
}

TEST(MeshCache, ARewrittenObjMissesEvenWithItsSizeAndModificationTimeKept) {
    CacheFixture f;
    static_cast<void>(f.load());
    // One digit of one vertex changed: the same size, and the old modification time put back, as a
    // tool that restores times (or a second-granular file system) would leave it.
    const fs::file_time_type modified = fs::last_write_time(f.obj);
    std::string bytes = readText(f.obj);
    const std::size_t vertex = bytes.find("\nv ");
    ASSERT_NE(vertex, std::string::npos);
    const std::size_t digit = bytes.find_first_of("123456789", vertex + 3);
    ASSERT_NE(digit, std::string::npos);
    bytes[digit] = bytes[digit] == '9' ? '8' : static_cast<char>(bytes[digit] + 1);
    writeText(f.obj, bytes);
    fs::last_write_time(f.obj, modified);
    ASSERT_EQ(fs::file_size(f.obj), bytes.size());
    const SceneDescription edited = f.load();
    EXPECT_TRUE(anyNoteHas(edited, "the OBJ file's content has changed")) << notes(edited);
    expectSameSoup(soupOf(f.load(false)), soupOf(edited));
    EXPECT_TRUE(anyNoteHas(f.load(), "read sphere.obj"));
    // Rewritten: other positions and one more segment.
    writeText(f.obj, sphereObj(12, 17, 0.07f));
    const SceneDescription rewritten = f.load();
    EXPECT_TRUE(anyNoteHas(rewritten, "out of date")) << notes(rewritten);
    const SceneDescription uncached = f.load(false);
    expectSameSoup(soupOf(uncached), soupOf(rewritten));
    const SceneDescription again = f.load();
    EXPECT_TRUE(anyNoteHas(again, "read sphere.obj")) << notes(again);
    expectSameSoup(soupOf(uncached), soupOf(again));
    EXPECT_EQ(f.entries().size(), 1u) << "a changed OBJ replaces its own entry";
}

TEST(MeshCache, TheKeyHashesTheFileInPiecesAsTheChecksumOfItsWholeText) {
    // keyOf reads the file a piece at a time; a load stores its entry under setContent of the text
    // it parsed. Both must give the same key, for a file of many pieces and an odd end.
    CacheFixture f;
    const std::string text = sphereObj(100, 120, 0.05f) + "# an odd end";
    ASSERT_GT(text.size(), std::size_t{1} << 20) << "many of keyOf's pieces of 256 KiB";
    writeText(f.obj, text);
    const std::optional<MeshCacheKey> key = MeshCache::keyOf(f.obj.string(), ObjOptions{}, TreeSettings{}, glm::dvec3(0.0));
    ASSERT_TRUE(key);
    EXPECT_EQ(key->objBytes, text.size());
    EXPECT_EQ(key->objContentHash, checksum(text.data(), text.size()));
    MeshCacheKey parsed = *key;
    parsed.setContent(text);
    EXPECT_EQ(parsed.objContentHash, key->objContentHash);
    parsed.setContent(text.substr(0, text.size() - 1));
    EXPECT_NE(parsed.objContentHash, key->objContentHash);
    EXPECT_FALSE(MeshCache::keyOf((f.folder.work() / "none.obj").string(), ObjOptions{}, TreeSettings{}, glm::dvec3(0.0)));
    EXPECT_FALSE(MeshCache::keyOf(f.folder.work().string(), ObjOptions{}, TreeSettings{}, glm::dvec3(0.0)));
}

TEST(MeshCache, AChangedMtlFileMissesAndGivesItsMaterials) {
    CacheFixture f;
    static_cast<void>(f.load());
    writeText(f.mtl, "newmtl red\nKd 0.1 0.8 0.1\nnewmtl glass\nKd 0 0 0\nillum 7\nNi 1.5\n");
    const SceneDescription changed = f.load();
    EXPECT_TRUE(anyNoteHas(changed, "material file 'sphere.mtl' has changed")) << notes(changed);
    const int red = changed.scene.findMaterial("sphere.obj/red");
    ASSERT_GE(red, 0);
    EXPECT_EQ(changed.scene.material(red).diffuse, glm::vec3(0.1f, 0.8f, 0.1f));
    // A removed MTL too: the faces then get the default material, as without the cache.
    fs::remove(f.mtl);
    const SceneDescription removed = f.load();
    EXPECT_TRUE(anyNoteHas(removed, "has changed")) << notes(removed);
    EXPECT_EQ(triangleMaterialNames(removed), triangleMaterialNames(f.load(false)));
    const SceneDescription again = f.load();
    EXPECT_TRUE(anyNoteHas(again, "read sphere.obj")) << notes(again);
    EXPECT_EQ(triangleMaterialNames(again), triangleMaterialNames(removed));
    EXPECT_EQ(again.warnings.size(), removed.warnings.size()) << "the missing MTL's warnings come from the entry";
}

TEST(MeshCache, AnotherEyeOrOtherOptionsMissAndAgreeWithAFreshLoad) {
    CacheFixture f;
    static_cast<void>(f.load());
    // Without a transform the positions are relative to the eye: another eye is another mesh.
    writeText(f.scene, sceneText("", "[0.5, 0.4, 3]"));
    const SceneDescription moved = f.load();
    EXPECT_TRUE(anyNoteHas(moved, "another eye")) << notes(moved);
    expectSameSoup(soupOf(f.load(false)), soupOf(moved));
    // With a transform they are the mesh's own, whatever the eye.
    writeText(f.scene, sceneText(", \"transform\": {\"translate\": [0, 0.1, 0]}", "[0.5, 0.4, 3]"));
    static_cast<void>(f.load());
    writeText(f.scene, sceneText(", \"transform\": {\"translate\": [0, 0.1, 0]}", "[0.7, 0.4, 3]"));
    const SceneDescription transformed = f.load();
    EXPECT_TRUE(anyNoteHas(transformed, "read sphere.obj")) << notes(transformed);
    EXPECT_TRUE(sameImage(render(f.load(false)), render(transformed)));
    // Smooth normals, another leaf size: entries of their own, each right.
    writeText(f.scene, sceneText(", \"smooth\": true"));
    static_cast<void>(f.load());
    LoadOptions leafSize;
    leafSize.meshCacheFolder = f.cache.string();
    leafSize.maxLeafSize = 8;
    static_cast<void>(loadSceneFile(f.scene.string(), leafSize));
    const SceneDescription leafSize8 = loadSceneFile(f.scene.string(), leafSize);
    EXPECT_TRUE(anyNoteHas(leafSize8, "read sphere.obj")) << notes(leafSize8);
    leafSize.meshCacheFolder.clear();
    expectSameSoup(soupOf(loadSceneFile(f.scene.string(), leafSize)), soupOf(leafSize8));
    const SceneDescription smooth = f.load();
    EXPECT_TRUE(anyNoteHas(smooth, "read sphere.obj")) << notes(smooth);
    expectSameSoup(soupOf(f.load(false)), soupOf(smooth));
}

TEST(MeshCache, AnEntryWithAFlippedByteIsRejectedByItsChecksum) {
    expectDamageIsNeverTrusted(
        [](const fs::path& entry) {
            std::string bytes = readText(entry);
            bytes[bytes.size() * 2 / 3] ^= 0x10;  // inside the arrays, far from the header
            writeText(entry, bytes);
        },
        "checksum");
}

TEST(MeshCache, ATruncatedEntryIsRejected) {
    expectDamageIsNeverTrusted([](const fs::path& entry) { fs::resize_file(entry, fs::file_size(entry) / 2); },
                               "damaged");
    expectDamageIsNeverTrusted([](const fs::path& entry) { fs::resize_file(entry, 5); }, "damaged");
    expectDamageIsNeverTrusted([](const fs::path& entry) { fs::resize_file(entry, 0); }, "damaged");
    // Shorter than a header's length and a checksum, with a length that would ask for terabytes.
    expectDamageIsNeverTrusted(
        [](const fs::path& entry) {
            std::string bytes = readText(entry).substr(0, 12);
            bytes[7] = '\x7f';
            writeText(entry, bytes);
        },
        "damaged");
}

TEST(MeshCache, AnEntryOfAnotherFormatOrOfGarbageIsRejected) {
    // The header's length field says more than the file holds.
    expectDamageIsNeverTrusted(
        [](const fs::path& entry) {
            std::string bytes = readText(entry);
            bytes[7] = '\x7f';
            writeText(entry, bytes);
        },
        "damaged");
    // Another format version (the field after the magic number), its header's checksum made right.
    expectDamageIsNeverTrusted(
        [](const fs::path& entry) {
            std::string bytes = readText(entry);
            std::uint64_t headerBytes = 0;
            std::memcpy(&headerBytes, bytes.data(), sizeof headerBytes);
            bytes[16] ^= 0x01;
            const std::uint64_t headerSum = checksum(bytes.data() + 8, static_cast<std::size_t>(headerBytes), headerBytes);
            std::memcpy(bytes.data() + 8 + headerBytes, &headerSum, sizeof headerSum);
            writeText(entry, bytes);
        },
        "another version of tessera");
    // A damaged header is not read at all.
    expectDamageIsNeverTrusted(
        [](const fs::path& entry) {
            std::string bytes = readText(entry);
            bytes[40] ^= 0x01;
            writeText(entry, bytes);
        },
        "header's checksum");
    expectDamageIsNeverTrusted(
        [](const fs::path& entry) { writeText(entry, std::string(4096, '\xff')); }, "damaged");
    // A folder where the entry should be cannot be read nor replaced: the mesh is loaded anyway.
    CacheFixture f;
    static_cast<void>(f.load());
    const fs::path entry = f.entries().front();
    fs::remove(entry);
    fs::create_directories(entry);
    const SceneDescription blocked = f.load();
    EXPECT_TRUE(anyNoteHas(blocked, "not a regular file")) << notes(blocked);
    EXPECT_TRUE(anyNoteHas(blocked, "is not cached")) << notes(blocked);
    expectSameSoup(soupOf(f.load(false)), soupOf(blocked));
}

TEST(MeshCache, TwoProcessesWritingAndReadingOneEntryAtOnceEachGetTheirMeshAndLeaveAWholeEntry) {
    // Two tessera processes render the same OBJ from two eyes, six times each, at the same time,
    // with one cache folder: the two eyes share one entry (its name does not hold the eye), so
    // nearly every load finds the other's entry, misses and writes its own while the other reads.
    CacheFixture f;
    writeText(f.obj, sphereObj(120, 160, 0.05f));  // 38,400 triangles: writes that take a while
    writeText(f.folder.work() / "a.json", sceneText("", "[0.3, 0.4, 3]"));
    writeText(f.folder.work() / "b.json", sceneText("", "[0.5, 0.4, 3]"));
    for (const char* eye : {"a", "b"}) {
        const RunResult reference =
            runTessera(f.folder, std::string("render ") + eye + ".json -o " + eye + "-reference.png --no-cache");
        ASSERT_EQ(reference.exitCode, 0) << reference.err;
    }
    ASSERT_FALSE(fs::exists(f.cache));
    writeText(f.folder.work() / "race.sh",
              "tessera=$1\n"
              "renders() { for i in 1 2 3 4 5 6; do\n"
              "  \"$tessera\" render \"$1.json\" -o \"$1-$i.png\" --verbose > /dev/null 2> \"$1-$i.err\" || echo \"$1-$i: exit $?\"\n"
              "done; }\n"
              "renders a & renders b & wait\n");
    const RunResult race = runTesseraUnder("sh race.sh", f.folder, "", 300);
    ASSERT_EQ(race.exitCode, 0) << race.err;
    EXPECT_EQ(race.out, "") << "every render exits 0";
    int written = 0;
    for (const char* eye : {"a", "b"}) {
        const std::string reference = readText(f.folder.work() / (std::string(eye) + "-reference.png"));
        for (int i = 1; i <= 6; ++i) {
            const std::string run = std::string(eye) + "-" + std::to_string(i);
            EXPECT_EQ(readText(f.folder.work() / (run + ".png")), reference) << run << ".png differs from the uncached render";
            const std::string err = readText(f.folder.work() / (run + ".err"));
            EXPECT_EQ(err.find("damaged"), std::string::npos) << run << " saw a torn entry:\n" << err;
            written += err.find("mesh cache: wrote sphere.obj") != std::string::npos ? 1 : 0;
        }
    }
    EXPECT_GE(written, 2) << "both processes wrote the entry";
    // What is left is one whole entry, of one of the two eyes, and no temporary file beside it.
    ASSERT_EQ(f.entries().size(), 1u);
    const MeshCache cache(f.cache.string());
    int found = 0;
    for (const glm::dvec3& eye : {glm::dvec3(0.3, 0.4, 3.0), glm::dvec3(0.5, 0.4, 3.0)}) {
        const std::optional<MeshCacheKey> key = MeshCache::keyOf(f.obj.string(), ObjOptions{}, TreeSettings{}, eye);
        ASSERT_TRUE(key);
        std::vector<std::string> findNotes;
        const std::optional<CachedMesh> mesh = cache.find(*key, mtlFilesIn(f.folder.work().string()), findNotes);
        found += mesh ? 1 : 0;
        if (!mesh) {
            ASSERT_EQ(findNotes.size(), 1u);
            EXPECT_NE(findNotes[0].find("another eye"), std::string::npos) << findNotes[0];
        } else {
            EXPECT_EQ(mesh->triangleCount(), soupOf(f.load(false)).triangleCount());
        }
    }
    EXPECT_EQ(found, 1);
}

TEST(MeshCache, ACacheFolderThatCannotBeMadeMeansNoCache) {
    CacheFixture f;
    writeText(f.folder.work() / "a-file", "not a folder");
    LoadOptions options;
    options.meshCacheFolder = (f.folder.work() / "a-file" / "tessera").string();
    const SceneDescription description = loadSceneFile(f.scene.string(), options);
    EXPECT_TRUE(anyNoteHas(description, "is not cached")) << notes(description);
    expectSameSoup(soupOf(f.load(false)), soupOf(description));
}

TEST(MeshCache, APreviewOfAnObjFramesItTheSameFromTheCache) {
    CacheFixture f;
    LoadOptions options;
    options.meshCacheFolder = f.cache.string();
    const SceneDescription first = loadSceneFile(f.obj.string(), options);
    const SceneDescription second = loadSceneFile(f.obj.string(), options);
    EXPECT_TRUE(anyNoteHas(second, "read sphere.obj")) << notes(second);
    EXPECT_EQ(second.worldCamera.eye, first.worldCamera.eye);
    EXPECT_EQ(second.worldCamera.lookAt, first.worldCamera.lookAt);
    expectSameSoup(soupOf(first), soupOf(second));
}

TEST(MeshCache, TheChecksumChangesWithAnyOneBitTheLengthAndTheSeed) {
    std::vector<unsigned char> bytes(100);
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        bytes[i] = static_cast<unsigned char>(i * 37 + 11);
    }
    const std::uint64_t sum = checksum(bytes.data(), bytes.size());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        for (int bit = 0; bit < 8; ++bit) {
            bytes[i] ^= static_cast<unsigned char>(1 << bit);
            ASSERT_NE(checksum(bytes.data(), bytes.size()), sum) << "byte " << i << " bit " << bit;
            bytes[i] ^= static_cast<unsigned char>(1 << bit);
        }
    }
    EXPECT_EQ(checksum(bytes.data(), bytes.size()), sum);
    EXPECT_NE(checksum(bytes.data(), bytes.size() - 1), sum);
    const std::vector<unsigned char> longer = [&] {
        std::vector<unsigned char> padded = bytes;
        padded.push_back(0);  // a zero more: a hash that padded the end with zeros would miss it
        return padded;
    }();
    EXPECT_NE(checksum(longer.data(), longer.size()), sum);
    EXPECT_NE(checksum(bytes.data(), bytes.size(), 1), sum) << "the seed counts";
    // It is XXH3-64 as published (github.com/Cyan4973/xxHash): its value for no bytes, seed 0, as
    // `xxhsum -H3` gives it for an empty file.
    EXPECT_EQ(checksum(nullptr, 0), 0x2D06800538D394C2ull);
}
