// Warnings a person can read (io/Warnings.hpp): one line per kind when a kind repeats, every
// warning with --verbose, and tinyobjloader's messages through the same channel.

#include "support/TesseraProcess.hpp"

#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/Warnings.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

using namespace tessera;
using tessera::testing::TempFolder;
namespace fs = std::filesystem;

namespace {

Warning warningOf(const std::string& kind, const std::string& name) {
    return {kind, "'" + name + "'", "f.mtl: " + name + " is odd"};
}

}  // namespace

TEST(Warnings, AKindThatRepeatsIsOneLineAtItsFirstPlaceWithACountAndTheFirstThreeExamples) {
    const Warnings warnings = {warningOf("odd names", "a"), warningOf("odd names", "b"), warningOf("lone", "x"),
                               warningOf("odd names", "c"), warningOf("odd names", "d"), warningOf("pair", "p"),
                               warningOf("pair", "q")};
    const std::vector<std::string> expected = {
        "4 odd names, e.g. 'a', 'b', 'c', ... (--verbose lists them all)",
        "f.mtl: x is odd",
        "2 pair, e.g. 'p', 'q' (--verbose lists them in full)",
    };
    EXPECT_EQ(warningLines(warnings, false), expected);
    const std::vector<std::string> verbose = {"f.mtl: a is odd", "f.mtl: b is odd", "f.mtl: x is odd", "f.mtl: c is odd",
                                              "f.mtl: d is odd", "f.mtl: p is odd", "f.mtl: q is odd"};
    EXPECT_EQ(warningLines(warnings, true), verbose);
    EXPECT_TRUE(warningLines({}, false).empty());
}

TEST(Warnings, TinyobjloadersBothDAndTrIsOneKindNamingEachMaterial) {
    std::string mtl;
    for (const char* name : {"wood", "metal", "glass", "stone"}) {
        mtl += std::string("newmtl ") + name + "\nKd 0.5 0.5 0.5\nd 1\nTr 0\n";
    }
    Scene scene;
    const int fallback = scene.addMaterial(Material{});
    Warnings warnings;
    const MtlSource files = [&](const std::string&, std::string&) -> std::optional<std::string> { return mtl; };
    loadObjText("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl wood\nf 1 2 3\n", "m.obj", files, ObjOptions{},
                fallback, scene, warnings);
    ASSERT_EQ(warnings.size(), 4u);
    for (const Warning& warning : warnings) {
        EXPECT_EQ(warning.text.rfind("m.obj: Both `d` and `Tr`", 0), 0u) << warning.text;
    }
    const std::vector<std::string> expected = {
        "4 materials give both `d` and `Tr` (tinyobjloader uses `d`), e.g. 'wood', 'metal', 'glass', ... "
        "(--verbose lists them all)"};
    EXPECT_EQ(warningLines(warnings, false), expected);
}

// The issue's case: an MTL whose texture names match their files only when letter case is ignored.
TEST(Warnings, CaseMismatchedTextureNamesPrintOneLineAndVerbosePrintsEach) {
    const TempFolder folder;
    const fs::path png = TESSERA_SOURCE_DIR "/tests/data/textures/gray2x2.png";
    std::string mtl;
    std::string obj = "mtllib room.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nvt 0 0\nvt 1 0\nvt 1 1\n";
    for (const char* name : {"Brick", "Floor", "Wall", "Roof", "Door"}) {
        fs::copy_file(png, folder.work() / (std::string(name) + ".PNG"));
        mtl += std::string("newmtl ") + name + "\nmap_Kd " + name + ".png\n";
        obj += std::string("usemtl ") + name + "\nf 1/1 2/2 3/3\n";
    }
    tessera::testing::writeText(folder.work() / "room.mtl", mtl);
    tessera::testing::writeText(folder.work() / "room.obj", obj);
    tessera::testing::writeText(folder.work() / "scene.json", R"({"camera": {"eye": [0, 3, 3], "look_at": [0, 0, 0]},
        "image": {"width": 8, "height": 8}, "lights": [{"position": [0, 3, 0], "intensity": 5}],
        "objects": [{"type": "mesh", "file": "room.obj"}]})");

    const auto warningLinesOf = [](const std::string& err) {
        std::vector<std::string> found;
        for (const std::string& line : tessera::testing::lines(err)) {
            if (line.rfind("tessera: warning: ", 0) == 0) {
                found.push_back(line);
            }
        }
        return found;
    };
    const auto run = tessera::testing::runTessera(folder, "render scene.json -o out.png --quiet");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const std::vector<std::string> expected = {
        "tessera: warning: 5 texture names matched a file only when letter case is ignored, e.g. 'Brick.png', "
        "'Floor.png', 'Wall.png', ... (--verbose lists them all)"};
    EXPECT_EQ(warningLinesOf(run.err), expected) << run.err;

    const auto verbose = tessera::testing::runTessera(folder, "info scene.json --verbose");
    ASSERT_EQ(verbose.exitCode, 0) << verbose.err;
    const std::vector<std::string> each = warningLinesOf(verbose.err);
    ASSERT_EQ(each.size(), 5u) << verbose.err;
    EXPECT_EQ(each[0], "tessera: warning: room.mtl: material 'Brick', map_Kd: texture 'Brick.png' not found; using "
                       "'Brick.PNG', whose name matches when letter case is ignored");
}
