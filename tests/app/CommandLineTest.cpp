// Tests of the real `tessera` executable: exit codes, messages, output files and --stats JSON.
// Each test works in its own temporary folder; the command runs with that folder as its current
// directory, and its stdout and stderr go to files in a separate capture folder, so that any stray
// file the program leaves behind shows up in the work folder's listing.
#include "support/TesseraProcess.hpp"
#include "tessera/io/SceneLoader.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using tessera::testing::describe;
using tessera::testing::lines;
using tessera::testing::readText;
using tessera::testing::RunResult;
using tessera::testing::runTessera;
using tessera::testing::shellQuote;
using tessera::testing::TempFolder;
using tessera::testing::writeText;


std::set<std::string> listFolder(const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) {
        names.insert(entry.path().filename().string());
    }
    return names;
}


std::uint32_t bigEndian32(const std::string& bytes, std::size_t at) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 3]));
}

// Width and height from a PNG's IHDR chunk; false if the file is not a PNG.
bool pngSize(const fs::path& path, std::uint32_t& width, std::uint32_t& height) {
    const std::string bytes = readText(path);
    if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || bytes.compare(12, 4, "IHDR") != 0) {
        return false;
    }
    width = bigEndian32(bytes, 16);
    height = bigEndian32(bytes, 20);
    return true;
}

// A small valid scene: a reflective sphere on a floor under one light.
const char* const tinyScene = R"({
  "camera": {"eye": [0, 1, 4], "look_at": [0, 0.5, 0], "fov": 45},
  "image": {"width": 16, "height": 12, "spp": 1},
  "render": {"ambient": 0.1, "background": [0.2, 0.3, 0.4], "max_depth": 3},
  "materials": {"shine": {"diffuse": [0.8, 0.2, 0.2], "specular": 0.3, "reflectivity": 0.2},
                "floor": {"diffuse": 0.6}},
  "lights": [{"position": [2, 4, 3], "intensity": 20}],
  "objects": [{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "shine"},
              {"type": "plane", "material": "floor"}]
})";

// A level camera over a black plane under a 0.25 gray sky: the top half of the image is sky and
// the bottom half is exactly black (no lights, no ambient).
const char* const horizonScene = R"({
  "camera": {"eye": [0, 1, 0], "look_at": [0, 1, -1], "fov": 60},
  "image": {"width": 6, "height": 4, "spp": 1},
  "render": {"ambient": 0, "background": 0.25},
  "objects": [{"type": "plane"}]
})";

// ---------------------------------------------------------------------------------------------
// Successful renders

TEST(CommandLineTest, ValidSceneRendersAPngAndLeavesNoOtherFiles) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    const RunResult run = runTessera(folder, "render scene.json -o out.png --stats stats.json -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    ASSERT_TRUE(pngSize(folder.work() / "out.png", width, height));
    EXPECT_EQ(width, 16u);
    EXPECT_EQ(height, 12u);
    EXPECT_EQ(listFolder(folder.work()), (std::set<std::string>{"scene.json", "out.png", "stats.json"}))
        << describe(listFolder(folder.work()));
}

TEST(CommandLineTest, StatsJsonHasEveryDocumentedKeyWithValuesMatchingTheRender) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    const RunResult run = runTessera(folder, "render scene.json -o out.ppm --spp 4 --stats stats.json -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    json stats;
    ASSERT_NO_THROW(stats = json::parse(readText(folder.work() / "stats.json")));

    for (const char* key : {"load", "build", "render", "write"}) {
        SCOPED_TRACE(std::string("time_s/") + key);
        ASSERT_TRUE(stats["time_s"][key].is_number());
        EXPECT_GE(stats["time_s"][key].get<double>(), 0.0);
    }
    for (const char* key : {"primary", "shadow", "reflection", "refraction"}) {
        SCOPED_TRACE(std::string("rays/") + key);
        ASSERT_TRUE(stats["rays"][key].is_number_integer());
    }
    ASSERT_TRUE(stats["mrays_per_s"].is_number());
    EXPECT_GE(stats["mrays_per_s"].get<double>(), 0.0);
    ASSERT_TRUE(stats["nan_pixels"].is_number_integer());

    EXPECT_EQ(stats["rays"]["primary"].get<std::uint64_t>(), 16u * 12u * 4u);
    EXPECT_GT(stats["rays"]["shadow"].get<std::uint64_t>(), 0u);      // one light
    EXPECT_GT(stats["rays"]["reflection"].get<std::uint64_t>(), 0u);  // a reflective sphere
    EXPECT_EQ(stats["rays"]["refraction"].get<std::uint64_t>(), 0u);  // nothing transparent
    EXPECT_EQ(stats["image"]["width"].get<int>(), 16);
    EXPECT_EQ(stats["image"]["height"].get<int>(), 12);
    EXPECT_EQ(stats["image"]["spp"].get<int>(), 4);
    EXPECT_EQ(stats["scene"]["objects"].get<int>(), 2);
    EXPECT_EQ(stats["scene"]["triangles"].get<int>(), 0);
    EXPECT_EQ(stats["scene"]["lights"].get<int>(), 1);
    EXPECT_EQ(stats["scene"]["materials"].get<int>(), 2);
    EXPECT_EQ(stats["nan_pixels"].get<int>(), 0);
}

TEST(CommandLineTest, WidthAndHeightFlagsOverrideTheSceneSize) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    const RunResult run = runTessera(folder, "render scene.json --width 21 --height 9 -o out.png -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    ASSERT_TRUE(pngSize(folder.work() / "out.png", width, height));
    EXPECT_EQ(width, 21u);
    EXPECT_EQ(height, 9u);
}

TEST(CommandLineTest, PpmOutputHasP6HeaderAndTopRowFirst) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", horizonScene);
    const RunResult run = runTessera(folder, "render scene.json -o out.ppm -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const std::string bytes = readText(folder.work() / "out.ppm");
    const std::string header = "P6\n6 4\n255\n";
    ASSERT_EQ(bytes.substr(0, header.size()), header);
    ASSERT_EQ(bytes.size(), header.size() + 6u * 4u * 3u);
    // sRGB(0.25) = 0.5371 -> 137; the sky is on top, the black plane below.
    const auto byteAt = [&](int x, int y, int c) {
        return static_cast<int>(static_cast<unsigned char>(bytes[header.size() + static_cast<std::size_t>((y * 6 + x) * 3 + c)]));
    };
    EXPECT_EQ(byteAt(0, 0, 0), 137);
    EXPECT_EQ(byteAt(5, 1, 2), 137);
    EXPECT_EQ(byteAt(0, 3, 0), 0);
    EXPECT_EQ(byteAt(5, 2, 1), 0);
}

TEST(CommandLineTest, PfmOutputHasPfHeaderAndStoresLinearFloatsBottomRowFirst) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", horizonScene);
    const RunResult run = runTessera(folder, "render scene.json -o out.pfm -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const std::string bytes = readText(folder.work() / "out.pfm");
    const std::string header = "PF\n6 4\n-1.0\n";  // negative scale: little-endian floats
    ASSERT_EQ(bytes.substr(0, header.size()), header);
    ASSERT_EQ(bytes.size(), header.size() + 6u * 4u * 3u * sizeof(float));
    const auto floatAt = [&](int fileRow, int x, int c) {
        float value = 0.0f;
        std::memcpy(&value, bytes.data() + header.size() + static_cast<std::size_t>((fileRow * 6 + x) * 3 + c) * sizeof(float),
                    sizeof value);
        return value;
    };
    for (int fileRow = 0; fileRow < 4; ++fileRow) {
        const float expected = fileRow < 2 ? 0.0f : 0.25f;  // the file's first rows are the image's bottom
        for (int x = 0; x < 6; ++x) {
            for (int c = 0; c < 3; ++c) {
                EXPECT_EQ(floatAt(fileRow, x, c), expected) << "file row " << fileRow << ", x " << x << ", channel " << c;
            }
        }
    }
}

TEST(CommandLineTest, NormalAovToPfmHoldsTheUnmappedPlaneNormal) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", horizonScene);
    const RunResult run = runTessera(folder, "render scene.json --aov normal -o normal.pfm -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const std::string bytes = readText(folder.work() / "normal.pfm");
    const std::string header = "PF\n6 4\n-1.0\n";
    ASSERT_EQ(bytes.substr(0, header.size()), header);
    ASSERT_EQ(bytes.size(), header.size() + 6u * 4u * 3u * sizeof(float));
    std::vector<float> values(6 * 4 * 3);
    std::memcpy(values.data(), bytes.data() + header.size(), values.size() * sizeof(float));
    // File row 0 is the image's bottom row: the plane, normal (0, 1, 0). The top rows miss: 0.
    EXPECT_FLOAT_EQ(values[0], 0.0f);
    EXPECT_FLOAT_EQ(values[1], 1.0f);
    EXPECT_FLOAT_EQ(values[2], 0.0f);
    EXPECT_FLOAT_EQ(values[values.size() - 2], 0.0f);
}

TEST(CommandLineTest, SceneOutputPathIsResolvedAgainstTheSceneFolder) {
    TempFolder folder;
    fs::create_directories(folder.work() / "scenes" / "renders");
    std::string scene = horizonScene;
    scene.replace(scene.find("\"spp\": 1"), 8, "\"spp\": 1, \"output\": \"renders/sky.png\"");
    writeText(folder.work() / "scenes" / "s.json", scene);
    const RunResult run = runTessera(folder, "render scenes/s.json -q");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_TRUE(fs::is_regular_file(folder.work() / "scenes" / "renders" / "sky.png"));
    EXPECT_EQ(listFolder(folder.work()), (std::set<std::string>{"scenes"}));
    EXPECT_EQ(listFolder(folder.work() / "scenes" / "renders"), (std::set<std::string>{"sky.png"}));
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit code, a one-line message naming the file and the problem, and no output left

struct BadCase {
    const char* name;         // identifies the case in test names
    const char* scene;        // written to scene.json in the work folder; nullptr: no scene.json
    const char* arguments;    // after `tessera`
    int exitCode;
    std::vector<std::string> fragments;  // each must appear in the first line of stderr
    bool cliHint = false;     // CLI11 parse errors add "Run with --help for more information."
    bool needsHugeImage = false;  // skipped where the machine has the memory to try 65536 x 65536
    const char* folderToCreate = nullptr;  // made in the work folder before the run
};

std::ostream& operator<<(std::ostream& out, const BadCase& c) {
    return out << c.name;
}

std::string sceneWith(const std::string& extra) {
    return R"({"camera": {"eye": [0, 1, 4], "look_at": [0, 0.5, 0], "fov": 45},
               "image": {"width": 8, "height": 6}, )" + extra + "}";
}

// Scene texts must outlive the test table: keep them in static strings.
const std::string badJson = "{\n  \"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n  \"image\": {\"width\": 8,}\n}\n";
const std::string unknownKey = sceneWith(R"("objects": [{"type": "sphere", "radiuss": 1}])");
const std::string wrongType = sceneWith(R"("objects": [{"type": "sphere", "radius": "big"}])");
const std::string overflow = sceneWith(R"("objects": [{"type": "sphere", "radius": 1e39}])");
const std::string radiusZero = sceneWith(R"("objects": [{"type": "sphere", "radius": 0}])");
const std::string radiusNegative = sceneWith(R"("objects": [{"type": "sphere", "radius": -1}])");
const std::string fovZero = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "fov": 0}})";
const std::string fov180 = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "fov": 180}})";
const std::string widthZero = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"width": 0}})";
const std::string hugeImage =
    R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"width": 65536, "height": 65536}})";
const std::string spp8 = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"spp": 8}})";
const std::string depthNegative = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "render": {"max_depth": -1}})";
const std::string unknownMaterial =
    sceneWith(R"("materials": {"shine": {}}, "objects": [{"type": "sphere", "material": "shien"}])");
const std::string upParallel = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 0, 2]}})";
const std::string lookAtEye = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 5]}})";
const std::string tooMuchLight = sceneWith(R"("materials": {"m": {"reflectivity": 0.6, "transparency": 0.5}})");
const std::string unknownType = sceneWith(R"("objects": [{"type": "shpere"}])");
const std::string outputIntoNowhere =
    R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"width": 8, "height": 6, "output": "nowhere/x.png"}})";
const std::string validScene = tinyScene;

std::vector<BadCase> badCases() {
    const char* valid = validScene.c_str();
    return {
        // Exit code 2: bad command-line usage.
        {"UnknownFlag", valid, "render scene.json --bogus -o out.png", 2, {"--bogus"}, true},
        {"MissingSceneArgument", valid, "render -o out.png", 2, {"scene", "required"}, true},
        {"SppNotAPerfectSquare", valid, "render scene.json --spp 5 -o out.png", 2, {"spp", "perfect square", "5"}},
        {"WidthZero", valid, "render scene.json --width 0 -o out.png", 2, {"--width: must be in [1, 2147483647], got 0"}},
        {"WidthNotANumber", valid, "render scene.json --width abc -o out.png", 2, {"--width", "abc"}, true},
        {"MaxDepthNegative", valid, "render scene.json --max-depth -1 -o out.png", 2, {"depth", "-1"}},
        {"TileZero", valid, "render scene.json --tile 0 -o out.png", 2, {"tile", "0"}},
        {"ThreadsNegative", valid, "render scene.json --threads -2 -o out.png", 2, {"threads", "-2"}},
        {"UnknownAov", valid, "render scene.json --aov bogus -o out.png", 2, {"--aov", "bogus"}, true},
        {"OutputIntoMissingFolder", valid, "render scene.json -o nowhere/out.png", 2,
         {"nowhere/out.png", "does not exist"}},
        {"OutputIsAFolder", valid, "render scene.json -o out.png", 2, {"out.png", "is a folder"}, false, false,
         "out.png"},
        {"OutputUnknownExtension", valid, "render scene.json -o out.jpg", 2, {"out.jpg", "unknown image format '.jpg'"}},
        {"StatsIntoMissingFolder", valid, "render scene.json -o out.png --stats nowhere/s.json", 2,
         {"nowhere/s.json"}},
        {"UnknownSubcommand", valid, "paint scene.json", 2, {"subcommand"}, true},
        {"NoSubcommand", valid, "", 2, {"subcommand"}, true},
        // Exit code 3: scene files that cannot be used.
        {"MalformedJson", badJson.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "line 3, column 24", "invalid JSON"}},
        {"UnknownKey", unknownKey.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/radiuss", "did you mean 'radius'"}},
        {"WrongType", wrongType.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/radius", "expected a number, got a string"}},
        {"FloatOverflow", overflow.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/radius", "not finite"}},
        {"RadiusZero", radiusZero.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/radius", "must be in (0, inf)"}},
        {"RadiusNegative", radiusNegative.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/radius", "got -1"}},
        {"FovZero", fovZero.c_str(), "render scene.json -o out.png", 3, {"scene.json", "/camera/fov", "(0, 180)"}},
        {"Fov180", fov180.c_str(), "render scene.json -o out.png", 3, {"scene.json", "/camera/fov", "got 180"}},
        {"WidthZeroInFile", widthZero.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/image/width", "got 0"}},
        {"ImageTooLargeForMemory", hugeImage.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "65536x65536", "needs"}, false, true},
        {"SppEightInFile", spp8.c_str(), "render scene.json -o out.png", 3, {"scene.json", "perfect square", "8"}},
        {"MaxDepthNegativeInFile", depthNegative.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/render/max_depth", "-1"}},
        {"UnknownMaterial", unknownMaterial.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/material", "'shien'", "did you mean 'shine'"}},
        {"MissingSceneFile", nullptr, "render missing.json -o out.png", 3, {"missing.json", "no such file"}},
        {"ScenePathIsAFolder", nullptr, "render folder.json -o out.png", 3, {"folder.json", "is a folder"}, false,
         false, "folder.json"},
        {"CameraUpParallelToView", upParallel.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/camera/up", "parallel"}},
        {"LookAtEqualsEye", lookAtEye.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/camera/look_at", "must differ from eye"}},
        {"ReflectivityPlusTransparencyOverOne", tooMuchLight.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/materials/m", "reflectivity + transparency"}},
        {"UnknownObjectType", unknownType.c_str(), "render scene.json -o out.png", 3,
         {"scene.json", "/objects/0/type", "'shpere'", "did you mean 'sphere'"}},
        {"SceneOutputIntoMissingFolder", outputIntoNowhere.c_str(), "render scene.json", 3,
         {"nowhere/x.png", "does not exist"}},
        {"InfoOnMalformedJson", badJson.c_str(), "info scene.json", 3, {"scene.json", "line 3, column 24"}},
    };
}

class CommandLineBadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(CommandLineBadInputTest, ExitsWithItsCodeOneLineMessageAndNoFilesLeftBehind) {
    const BadCase& c = GetParam();
    if (c.needsHugeImage) {
        const double available = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
        if (available >= 65536.0 * 65536.0 * 18.0) {
            GTEST_SKIP() << "this machine has enough memory to start a 65536 x 65536 render";
        }
    }
    TempFolder folder;
    if (c.scene != nullptr) {
        writeText(folder.work() / "scene.json", c.scene);
    }
    if (c.folderToCreate != nullptr) {
        fs::create_directories(folder.work() / c.folderToCreate);
    }
    const std::set<std::string> before = listFolder(folder.work());

    const RunResult run = runTessera(folder, c.arguments);

    EXPECT_EQ(run.exitCode, c.exitCode) << "stderr: " << run.err;
    const std::vector<std::string> message = lines(run.err);
    ASSERT_FALSE(message.empty()) << "nothing on stderr";
    for (const std::string& fragment : c.fragments) {
        EXPECT_NE(message[0].find(fragment), std::string::npos)
            << "'" << fragment << "' missing from: " << message[0];
    }
    if (c.cliHint) {
        EXPECT_LE(message.size(), 2u) << run.err;
        if (message.size() == 2) {
            EXPECT_NE(message[1].find("--help"), std::string::npos) << run.err;
        }
    } else {
        EXPECT_EQ(message.size(), 1u) << run.err;
        EXPECT_EQ(message[0].rfind("tessera: error: ", 0), 0u) << message[0];
    }
    EXPECT_EQ(run.out, "") << "errors belong on stderr";
    EXPECT_EQ(listFolder(folder.work()), before) << "left behind: " << describe(listFolder(folder.work()));
}

INSTANTIATE_TEST_SUITE_P(CommandLine, CommandLineBadInputTest, ::testing::ValuesIn(badCases()),
                         [](const ::testing::TestParamInfo<BadCase>& param) { return std::string(param.param.name); });

// A 20 MB string is not echoed whole into the error line, wherever the message quotes it: an object
// type (quoted by the object reader) or an unterminated string (nlohmann's "last read" token).
TEST(CommandLineTest, AHugeStringInASceneIsCutInItsErrorLine) {
    TempFolder folder;
    const std::string huge(20'000'000, 'x');
    writeText(folder.work() / "type.json",
              R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": [{"type": ")" + huge + "\"}]}");
    writeText(folder.work() / "open.json", R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "x": ")" + huge);
    for (const char* scene : {"type.json", "open.json"}) {
        const RunResult run = runTessera(folder, std::string("render ") + scene + " -o out.png");
        EXPECT_EQ(run.exitCode, 3) << run.err.substr(0, 300);
        EXPECT_LT(run.err.size(), 600u) << run.err.substr(0, 300);
        EXPECT_NE(run.err.find("'" + std::string(scene[0] == 'o' ? "\"" : "") + std::string(64 - (scene[0] == 'o'), 'x') +
                               "..." + std::string(64, 'x') + "' (" +
                               std::to_string(huge.size() + (scene[0] == 'o' ? 1 : 0)) + " bytes)"),
                  std::string::npos)
            << run.err.substr(0, 600);
        EXPECT_EQ(lines(run.err).size(), 1u);
    }
}

// ---------------------------------------------------------------------------------------------
// Output files: checked before rendering, committed together, never over what the user protected

// The temporary file of the atomic write adds 12 bytes to the name ("." and ".tmp-XXXXXX"): a
// 250-byte name, legal on its own, must still be written (it once failed after the whole render).
TEST(CommandLineOutputs, AnOutputNameOf250BytesIsWrittenAndLeavesNoTemporaryFile) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    const std::string name = std::string(246, 'a') + ".ppm";
    const RunResult run = runTessera(folder, "render scene.json -q -o " + name);
    EXPECT_EQ(run.exitCode, 0) << run.err;
    EXPECT_EQ(listFolder(folder.work()), (std::set<std::string>{"scene.json", name}));
}

TEST(CommandLineTest, TextureFilterTakesTheSceneKeysNamesAndRefusesOthersWithExitCodeTwo) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    for (const char* filter : {"bilinear", "trilinear"}) {
        const RunResult run = runTessera(folder, std::string("render scene.json -q -o out.png --texture-filter ") + filter);
        EXPECT_EQ(run.exitCode, 0) << filter << ": " << run.err;
    }
    const RunResult bad = runTessera(folder, "render scene.json -q -o bad.png --texture-filter nearest");
    EXPECT_EQ(bad.exitCode, 2) << bad.err;
    EXPECT_NE(bad.err.find("--texture-filter"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(folder.work() / "bad.png"));
}

TEST(CommandLineOutputs, AReadOnlyOutputFileIsRefusedBeforeRenderingAndKeptAsItWas) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    writeText(folder.work() / "out.png", "the user's");
    fs::permissions(folder.work() / "out.png", fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    const RunResult run = runTessera(folder, "render scene.json -o out.png");
    EXPECT_EQ(run.exitCode, 2) << run.err;
    EXPECT_NE(run.err.find("cannot write 'out.png': the file exists and is read-only"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("rendering"), std::string::npos) << "refused only after rendering: " << run.err;
    EXPECT_EQ(readText(folder.work() / "out.png"), "the user's");
    EXPECT_EQ(fs::status(folder.work() / "out.png").permissions(),
              fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    EXPECT_EQ(listFolder(folder.work()), (std::set<std::string>{"scene.json", "out.png"}));
}

TEST(CommandLineOutputs, AReplacedOutputFileKeepsItsPermissions) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    writeText(folder.work() / "out.png", "old");
    const fs::perms mode = fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read;  // 0640
    fs::permissions(folder.work() / "out.png", mode);
    const RunResult run = runTessera(folder, "render scene.json -q -o out.png");
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(readText(folder.work() / "out.png"), "old");
    EXPECT_EQ(fs::status(folder.work() / "out.png").permissions(), mode);
}

TEST(CommandLineOutputs, AFifoAtTheOutputPathIsRefusedBeforeRendering) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    ASSERT_EQ(::mkfifo((folder.work() / "out.png").c_str(), 0644), 0);
    const RunResult run = runTessera(folder, "render scene.json -o out.png");
    EXPECT_EQ(run.exitCode, 2) << run.err;
    EXPECT_NE(run.err.find("cannot write 'out.png': it is a device, a FIFO or a socket"), std::string::npos) << run.err;
    EXPECT_TRUE(fs::is_fifo(folder.work() / "out.png"));
}

// The image and the --stats file are committed together: when the stats cannot be written (here a
// 512-byte RLIMIT_FSIZE, which the 14-byte PPM of a 1 x 1 image passes and the stats JSON does
// not), the run fails and leaves neither, not the image alone.
TEST(CommandLineOutputs, StatsThatCannotBeWrittenLeaveNoImageEither) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", tinyScene);
    const std::string limited = "sh -c 'trap \"\" XFSZ; exec \"$0\" \"$@\"' prlimit --fsize=512 --core=0";
    const RunResult run = tessera::testing::runTesseraUnder(
        limited, folder, "render scene.json -q --width 1 --height 1 -o out.ppm --stats stats.json");
    EXPECT_EQ(run.exitCode, 1) << run.err;
    EXPECT_NE(run.err.find("cannot write 'stats.json'"), std::string::npos) << run.err;
    EXPECT_EQ(listFolder(folder.work()), (std::set<std::string>{"scene.json"}));
}

// ---------------------------------------------------------------------------------------------
// info and help

TEST(CommandLineTest, InfoOnDefaultScenePrintsObjectTriangleMaterialAndLightCounts) {
    TempFolder folder;
    const std::string path = std::string(TESSERA_SOURCE_DIR) + "/scenes/default.json";
    const tessera::SceneDescription description = tessera::loadSceneFile(path);
    const RunResult run = runTessera(folder, "info " + shellQuote(path));
    ASSERT_EQ(run.exitCode, 0) << run.err;
    const auto expectCount = [&](const std::string& label, std::size_t count) {
        const std::regex pattern("(^|\\n)" + label + "\\s+" + std::to_string(count) + "\\b");
        EXPECT_TRUE(std::regex_search(run.out, pattern)) << label << " " << count << " not in:\n" << run.out;
    };
    expectCount("objects", description.scene.objects().size());
    expectCount("triangles", description.scene.triangleCount());
    expectCount("materials", description.scene.materials().size());
    expectCount("lights", description.scene.lights().size());
    EXPECT_GT(description.scene.objects().size(), 0u);
    EXPECT_GT(description.scene.lights().size(), 0u);
    EXPECT_EQ(listFolder(folder.work()), std::set<std::string>{});  // info writes nothing
}

TEST(CommandLineTest, HelpExitsZeroAndNamesBothSubcommands) {
    TempFolder folder;
    const RunResult run = runTessera(folder, "--help");
    EXPECT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(run.out.find("render"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("info"), std::string::npos) << run.out;
}

TEST(CommandLineTest, RenderHelpExitsZeroAndListsTheSppOption) {
    TempFolder folder;
    const RunResult run = runTessera(folder, "render --help");
    EXPECT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(run.out.find("--spp"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("--no-jitter"), std::string::npos) << run.out;
}

}  // namespace

TEST(CommandLineTest, TheMeshCacheIsWrittenByAFirstRenderReadByTheNextAndLeftAloneWithNoCache) {
    TempFolder folder;
    std::string obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 0 0.5\n";
    obj += "f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n";
    writeText(folder.work() / "pyramid.obj", obj);
    writeText(folder.work() / "scene.json",
              R"({"camera": {"eye": [0, -2, 3], "look_at": [0, 0, 0]}, "image": {"width": 32, "height": 24},
                  "lights": [{"position": [1, -2, 4], "intensity": 10}],
                  "objects": [{"type": "mesh", "file": "pyramid.obj"}]})");
    const fs::path cache = folder.cacheHome() / "tessera";

    const RunResult bypassed = runTessera(folder, "render scene.json -o none.png --quiet --verbose --no-cache");
    ASSERT_EQ(bypassed.exitCode, 0) << bypassed.err;
    EXPECT_FALSE(fs::exists(cache)) << "--no-cache reads and writes nothing";
    EXPECT_EQ(bypassed.err.find("mesh cache"), std::string::npos) << bypassed.err;

    const RunResult first = runTessera(folder, "render scene.json -o first.png --quiet --verbose");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    EXPECT_NE(first.err.find("tessera: note: mesh cache: no entry for pyramid.obj"), std::string::npos) << first.err;
    EXPECT_NE(first.err.find("tessera: note: mesh cache: wrote pyramid.obj"), std::string::npos) << first.err;
    ASSERT_EQ(listFolder(cache).size(), 1u);

    const RunResult second = runTessera(folder, "render scene.json -o second.png --quiet --verbose");
    ASSERT_EQ(second.exitCode, 0) << second.err;
    EXPECT_NE(second.err.find("tessera: note: mesh cache: read pyramid.obj"), std::string::npos) << second.err;
    EXPECT_EQ(readText(folder.work() / "second.png"), readText(folder.work() / "first.png"));
    EXPECT_EQ(readText(folder.work() / "none.png"), readText(folder.work() / "first.png"));

    // Without --verbose the cache says nothing; `info` reads it too.
    const RunResult quiet = runTessera(folder, "info scene.json");
    ASSERT_EQ(quiet.exitCode, 0) << quiet.err;
    EXPECT_EQ(quiet.err.find("note:"), std::string::npos) << quiet.err;
    const RunResult info = runTessera(folder, "info scene.json --verbose");
    EXPECT_NE(info.err.find("mesh cache: read pyramid.obj"), std::string::npos) << info.err;
    EXPECT_EQ(listFolder(folder.work()), (std::set<std::string>{"first.png", "none.png", "pyramid.obj", "scene.json",
                                                                "second.png"}));
}
