// readInputFile: only regular files are read (docs/reliability.md); and loadObjText, the OBJ
// loader's in-memory entry point, with MTL text from an MtlSource.
#include "tessera/core/Error.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/ObjLoader.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

std::string errorOf(const std::string& path, const InputKind& kind = sceneFileInput) {
    try {
        readInputFile(path, kind);
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "";
}

TEST(InputFile, ReadsARegularFileWholeIncludingNulBytes) {
    const fs::path path = fs::temp_directory_path() / ("tessera-input-" + std::to_string(::getpid()) + ".txt");
    const std::string bytes("a\0b\nc", 5);
    std::ofstream(path, std::ios::binary) << bytes;
    EXPECT_EQ(readInputFile(path.string(), sceneFileInput), bytes);
    fs::remove(path);
}

TEST(InputFile, RefusesWhatIsNotARegularFileNamingIt) {
    EXPECT_EQ(errorOf("/nonexistent/x.json"), "/nonexistent/x.json: no such file");
    EXPECT_EQ(errorOf("/"), "/: is a folder, not a scene file");
    EXPECT_EQ(errorOf("/dev/zero"), "/dev/zero: is a device, a FIFO or a socket, not a scene file");
    EXPECT_EQ(errorOf("/dev/urandom", imageFileInput), "/dev/urandom: is a device, a FIFO or a socket, not an image");
}

// A FIFO opened for reading waits for a writer; the reader must refuse it at once instead. Were it
// to block, the test would hang and CTest's timeout would fail it.
TEST(InputFile, RefusesAFifoWithoutWaitingForAWriter) {
    const fs::path path = fs::temp_directory_path() / ("tessera-fifo-" + std::to_string(::getpid()));
    fs::remove(path);
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    EXPECT_EQ(errorOf(path.string(), objFileInput), path.string() + ": is a device, a FIFO or a socket, not an OBJ file");
    fs::remove(path);
}

TEST(InputFile, RefusesAFileOverItsKindsLimitBeforeReadingIt) {
    const fs::path path = fs::temp_directory_path() / ("tessera-large-" + std::to_string(::getpid()) + ".json");
    {
        std::ofstream out(path, std::ios::binary);
        out << "{}";
    }
    // A sparse file one byte over the limit: its size is checked, its bytes are never read.
    fs::resize_file(path, sceneFileInput.maxBytes + 1);
    EXPECT_EQ(errorOf(path.string()), path.string() + ": is 268435457 bytes, more than a scene file may be (256 MiB)");
    fs::resize_file(path, 2);
    EXPECT_EQ(readInputFile(path.string(), sceneFileInput), "{}");
    fs::remove(path);
}

TEST(ObjText, MaterialsComeFromTheMtlSourceByTheirMtllibName) {
    Scene scene;
    const int fallback = scene.addMaterial(Material{});
    tessera::Warnings warnings;
    std::string asked;
    const MtlSource mtl = [&](const std::string& name, std::string&) -> std::optional<std::string> {
        asked = name;
        return std::string("newmtl red\nKd 1 0 0\n");
    };
    const std::string obj = "mtllib colors.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    const Mesh mesh = loadObjText(obj, "in-memory.obj", mtl, ObjOptions{}, fallback, scene, warnings);
    EXPECT_EQ(asked, "colors.mtl");
    ASSERT_EQ(mesh.materials.size(), 1u);
    const Material& red = scene.material(mesh.materials[0]);
    EXPECT_EQ(red.name, "in-memory.obj/red");
    EXPECT_EQ(red.diffuse, glm::vec3(1.0f, 0.0f, 0.0f));
    EXPECT_TRUE(warnings.empty());
}

// tinyobjloader keeps face indices in an int: 4294967295 would wrap to -1 (the previous vertex) and
// make a triangle of vertices the file never named. The loader refuses such an index itself, with
// the line and the column of the index.
TEST(ObjText, FaceIndicesBeyondAnIntAreErrorsNamingLineAndColumn) {
    const auto errorFor = [](const std::string& face) {
        Scene scene;
        const int fallback = scene.addMaterial(Material{});
        tessera::Warnings warnings;
        const MtlSource noMtl = [](const std::string&, std::string&) -> std::optional<std::string> { return std::nullopt; };
        try {
            loadObjText("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + face + "\n", "in.obj", noMtl, ObjOptions{}, fallback, scene,
                        warnings);
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            return std::string(error.what());
        }
        return std::string("no error");
    };
    const std::string range = " is out of range: an OBJ index must lie within +-2147483647";
    EXPECT_EQ(errorFor("f 1 2 4294967295"), "in.obj: line 4, column 7: face index '4294967295'" + range);
    EXPECT_EQ(errorFor("f 1 2 -3000000000"), "in.obj: line 4, column 7: face index '-3000000000'" + range);
    EXPECT_EQ(errorFor("f 1/99999999999999999999999/1 2 3"),
              "in.obj: line 4, column 5: face index '99999999999999999999999'" + range);
    EXPECT_EQ(errorFor("  f 1 2//2147483648"), "in.obj: line 4, column 10: face index '2147483648'" + range);
    // The largest index an int holds is in range here; it is then out of range of the vertices.
    EXPECT_EQ(errorFor("f 1 2 2147483647").find(range), std::string::npos);
}

TEST(ObjText, AnMtlTheSourceCannotGiveIsAWarningWithItsReason) {
    Scene scene;
    const int fallback = scene.addMaterial(Material{});
    tessera::Warnings warnings;
    const MtlSource mtl = [](const std::string&, std::string& problem) -> std::optional<std::string> {
        problem = "cannot be used: no.mtl: is a device";
        return std::nullopt;
    };
    const Mesh mesh = loadObjText("mtllib no.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "x.obj", mtl, ObjOptions{},
                                  fallback, scene, warnings);
    ASSERT_EQ(mesh.materials.size(), 1u);
    EXPECT_EQ(mesh.materials[0], fallback);
    ASSERT_FALSE(warnings.empty());
    EXPECT_EQ(warnings[0].text, "x.obj: material file 'no.mtl' cannot be used: no.mtl: is a device");
}

}  // namespace
