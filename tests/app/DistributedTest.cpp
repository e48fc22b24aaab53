// Tests of distributed rendering: `mpirun --oversubscribe --allow-run-as-root -np 3 tessera ...` on
// this machine must write exactly what one process writes, for `render` and for `animate`
// (resuming included), and must fail cleanly, once, on a bad scene.
#include "support/TesseraProcess.hpp"
#include "tessera/io/FrameSet.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using tessera::testing::readText;
using tessera::testing::RunResult;
using tessera::testing::runTessera;
using tessera::testing::runTesseraUnder;
using tessera::testing::TempFolder;
using tessera::testing::writeText;


// Three ranks on this machine: rank 0 hands out the work, ranks 1 and 2 render, 1 thread each.
// Shared-memory transfers without single-copy (cross-memory attach), which containers that forbid
// ptrace refuse; the messages here are small, so nothing is lost.
const std::string mpirun = std::string("'") + TESSERA_MPIEXEC +
                           "' --oversubscribe --allow-run-as-root --mca btl_vader_single_copy_mechanism none -np 3";

// Glass, a mirror and a textured floor (every shading path), a moving sphere and light; tiles of
// 8 pixels so that a 61 x 37 image (edge tiles cut short) has 40 tiles to hand out.
const char* const scene = R"({
  "camera": {"eye": [0, 1.5, 6], "look_at": [0, 0.5, 0], "fov": 40},
  "image": {"width": 61, "height": 37, "spp": 4, "tile": 8},
  "render": {"ambient": 0.1, "background": [0.2, 0.3, 0.4], "max_depth": 4, "seed": 7},
  "materials": {"glass": {"transparency": 0.9, "ior": 1.5, "specular": 1, "shininess": 500},
                "mirror": {"reflectivity": 0.8},
                "floor": {"texture": {"type": "checkerboard", "scale": 2}}},
  "lights": [{"position": [2, 4, 3], "intensity": 20}],
  "objects": [{"type": "sphere", "center": [-0.6, 0.5, 0], "radius": 0.5, "material": "glass"},
              {"type": "sphere", "center": [0.7, 0.6, -0.5], "radius": 0.6, "material": "mirror"},
              {"type": "plane", "material": "floor"}],
  "animation": {"frames": 7,
                "objects": [{"object": 0, "translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 7, "value": [1, 0, 1]}]}}],
                "lights": [{"light": 0, "position": {"interpolation": "ease", "keys": [{"frame": 1, "value": [2, 4, 3]}, {"frame": 7, "value": [-2, 4, 3]}]}}]}
})";

TEST(DistributedTest, RenderOverThreeRanksIsBitIdenticalToOneProcess) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", scene);
    for (const std::string frame : {"", " --frame 4"}) {
        const RunResult single = runTessera(folder, "render scene.json -o single.pfm --stats single.json --quiet --threads 2" + frame);
        ASSERT_EQ(single.exitCode, 0) << single.err;
        const RunResult distributed =
            runTesseraUnder(mpirun, folder, "render scene.json -o mpi.pfm --stats mpi.json --threads 1" + frame);
        ASSERT_EQ(distributed.exitCode, 0) << distributed.err;
        // Printed by rank 0 alone: three processes that each rendered everything would print it
        // not at all.
        EXPECT_NE(distributed.out.find("mpi        40 tiles handed out by rank 0 to 2 ranks"), std::string::npos)
            << distributed.out;
        const std::string expected = readText(folder.work() / "single.pfm");
        ASSERT_GT(expected.size(), 61u * 37u * 12u);
        EXPECT_TRUE(readText(folder.work() / "mpi.pfm") == expected) << "the floats differ" << frame;
        const auto singleStats = nlohmann::json::parse(readText(folder.work() / "single.json"));
        const auto mpiStats = nlohmann::json::parse(readText(folder.work() / "mpi.json"));
        EXPECT_EQ(mpiStats["rays"], singleStats["rays"]) << frame;
        EXPECT_EQ(mpiStats["nan_pixels"], singleStats["nan_pixels"]) << frame;
        EXPECT_GT(singleStats["rays"]["refraction"].get<long long>(), 0);
    }
}

// Adaptive sampling decides each pixel's samples from its own samples and its neighbours' first
// rounds, which each batch of tiles traces once for its tiles and the pixels around them: the
// ranks, each with its batches of tiles, write what one process writes, and their sample counts add
// up to its; their rays do too, but for the first rounds around each batch, which the batches on
// both sides of them trace (which batch gets which tiles is the ranks' race, so only a bound).
TEST(DistributedTest, AdaptiveRenderOverThreeRanksIsBitIdenticalToOneProcessWithTheSameSampleCounts) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", scene);
    const std::string flags = " --adaptive --min-spp 4 --max-spp 64 --adaptive-threshold 0.001";
    const RunResult single = runTessera(folder, "render scene.json -o single.pfm --stats single.json --quiet --threads 2" + flags);
    ASSERT_EQ(single.exitCode, 0) << single.err;
    const RunResult distributed =
        runTesseraUnder(mpirun, folder, "render scene.json -o mpi.pfm --stats mpi.json --quiet --threads 1" + flags);
    ASSERT_EQ(distributed.exitCode, 0) << distributed.err;
    const std::string expected = readText(folder.work() / "single.pfm");
    ASSERT_GT(expected.size(), 61u * 37u * 12u);
    EXPECT_TRUE(readText(folder.work() / "mpi.pfm") == expected) << "the floats differ";
    const auto singleStats = nlohmann::json::parse(readText(folder.work() / "single.json"));
    const auto mpiStats = nlohmann::json::parse(readText(folder.work() / "mpi.json"));
    EXPECT_EQ(mpiStats["samples_per_pixel"], singleStats["samples_per_pixel"]);
    EXPECT_GE(mpiStats["rays"]["primary"].get<long long>(), singleStats["rays"]["primary"].get<long long>());
    EXPECT_GE(mpiStats["rays"]["total"].get<long long>(), singleStats["rays"]["total"].get<long long>());
    // One process traces each first round once: its camera rays are its samples.
    EXPECT_NEAR(singleStats["rays"]["primary"].get<double>(),
                61.0 * 37.0 * singleStats["samples_per_pixel"]["mean"].get<double>(), 0.5);
    EXPECT_EQ(singleStats["samples_per_pixel"]["min"].get<int>(), 4);
    EXPECT_EQ(singleStats["samples_per_pixel"]["max"].get<int>(), 64);
}

TEST(DistributedTest, AnimateOverThreeRanksWritesTheFramesOfOneProcessAndResumes) {
    TempFolder folder;
    writeText(folder.work() / "scene.json", scene);
    const RunResult single = runTessera(folder, "animate scene.json -o single --quiet --threads 2");
    ASSERT_EQ(single.exitCode, 0) << single.err;
    const RunResult distributed = runTesseraUnder(mpirun, folder, "animate scene.json -o mpi --threads 1");
    ASSERT_EQ(distributed.exitCode, 0) << distributed.err;
    EXPECT_NE(distributed.out.find("7 frames over 2 MPI ranks"), std::string::npos) << distributed.out;
    EXPECT_NE(distributed.out.find("7 frames rendered"), std::string::npos) << distributed.out;
    const auto same = [&](int frame) {
        const std::string name = tessera::frameFileName(frame, 7);
        const std::string expected = readText(folder.work() / "single" / name);
        return !expected.empty() && readText(folder.work() / "mpi" / name) == expected;
    };
    for (int frame = 1; frame <= 7; ++frame) {
        EXPECT_TRUE(same(frame)) << "frame " << frame;
    }
    EXPECT_EQ(std::distance(fs::directory_iterator(folder.work() / "mpi"), fs::directory_iterator{}), 7);

    // A rerun after losing frame 2 and with frame 5 cut short renders exactly those two.
    fs::remove(folder.work() / "mpi" / tessera::frameFileName(2, 7));
    const fs::path fifth = folder.work() / "mpi" / tessera::frameFileName(5, 7);
    const std::string complete = readText(fifth);
    writeText(fifth, complete.substr(0, complete.size() / 3));
    const RunResult resumed = runTesseraUnder(mpirun, folder, "animate scene.json -o mpi --threads 1");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    EXPECT_NE(resumed.out.find("2 frames rendered (1 again, damaged on disk), 5 on disk skipped"), std::string::npos)
        << resumed.out;
    EXPECT_NE(resumed.out.find("frame 2 "), std::string::npos) << resumed.out;
    EXPECT_NE(resumed.out.find("frame 5 "), std::string::npos) << resumed.out;
    EXPECT_EQ(resumed.out.find("frame 3 "), std::string::npos) << resumed.out;
    for (int frame = 1; frame <= 7; ++frame) {
        EXPECT_TRUE(same(frame)) << "frame " << frame << " after resuming";
    }
}

TEST(DistributedTest, ABadSceneEndsEveryRankWithExitCode3AndOneMessage) {
    TempFolder folder;
    writeText(folder.work() / "bad.json", R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": [{"type": "sphere", "radius": -1}]})");
    for (const char* command : {"render bad.json -o out.png", "animate bad.json -o frames"}) {
        const RunResult result = runTesseraUnder(mpirun, folder, command);
        EXPECT_EQ(result.exitCode, 3) << command << ": " << result.err;
        const std::string message = "/objects/0/radius: must be in (0, inf), got -1";
        const std::size_t first = result.err.find(message);
        EXPECT_NE(first, std::string::npos) << result.err;
        EXPECT_EQ(result.err.find(message, first + 1), std::string::npos) << "printed more than once:\n" << result.err;
        EXPECT_FALSE(fs::exists(folder.work() / "out.png"));
        EXPECT_FALSE(fs::exists(folder.work() / "frames"));
    }
}

}  // namespace
