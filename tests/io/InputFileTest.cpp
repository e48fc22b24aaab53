// readInputFile: only regular files are read (docs/reliability.md); and loadObjText, the OBJ
// loader's in-memory entry point, with MTL text from an MtlSource.
#include "tessera/core/Error.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/ObjLoader.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

std::string errorOf(const std::string& path) {
    try {
        readInputFile(path, "a scene file");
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
    EXPECT_EQ(readInputFile(path.string(), "a scene file"), bytes);
    fs::remove(path);
}

TEST(InputFile, RefusesWhatIsNotARegularFileNamingIt) {
    EXPECT_EQ(errorOf("/nonexistent/x.json"), "/nonexistent/x.json: no such file");
    EXPECT_EQ(errorOf("/"), "/: is a folder, not a scene file");
    EXPECT_EQ(errorOf("/dev/zero"), "/dev/zero: is a device, a FIFO or a socket, not a scene file");
}

TEST(ObjText, MaterialsComeFromTheMtlSourceByTheirMtllibName) {
    Scene scene;
    const int fallback = scene.addMaterial(Material{});
    std::vector<std::string> warnings;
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

TEST(ObjText, AnMtlTheSourceCannotGiveIsAWarningWithItsReason) {
    Scene scene;
    const int fallback = scene.addMaterial(Material{});
    std::vector<std::string> warnings;
    const MtlSource mtl = [](const std::string&, std::string& problem) -> std::optional<std::string> {
        problem = "cannot be used: no.mtl: is a device";
        return std::nullopt;
    };
    const Mesh mesh = loadObjText("mtllib no.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "x.obj", mtl, ObjOptions{},
                                  fallback, scene, warnings);
    ASSERT_EQ(mesh.materials.size(), 1u);
    EXPECT_EQ(mesh.materials[0], fallback);
    ASSERT_FALSE(warnings.empty());
    EXPECT_EQ(warnings[0], "x.obj: material file 'no.mtl' cannot be used: no.mtl: is a device");
}

}  // namespace
