// The machinery of `make bench` (BenchTables, TraversalProbe): medians, warm-up and repeats,
// extrapolation from sampled pixels, image error, CSV output, the bench-side traversal and the leak
// counter of the intersector table.
#include "tessera/bench/Bench.hpp"
#include "tessera/bench/BenchTables.hpp"
#include "tessera/bench/ClosedMeshes.hpp"
#include "tessera/bench/TraversalProbe.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/TriangleSoup.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace tessera {
namespace {

constexpr float inf = std::numeric_limits<float>::infinity();

TEST(BenchMeasurement, MedianOfOddAndEvenCountsWithMinAndMax) {
    const Measurement odd = Measurement::of({5.0, 1.0, 3.0});
    EXPECT_EQ(odd.median, 3.0);
    EXPECT_EQ(odd.min, 1.0);
    EXPECT_EQ(odd.max, 5.0);
    const Measurement even = Measurement::of({4.0, 1.0, 2.0, 10.0});
    EXPECT_EQ(even.median, 3.0);
    EXPECT_EQ(even.min, 1.0);
    EXPECT_EQ(even.max, 10.0);
}

// A fake clock: each run advances time by one more second than the run before, so the warm-up
// (1 s) must be left out of the statistics of the timed runs (2, 3, 4 s).
TEST(BenchMeasurement, TimeRunsWarmsUpOnceThenTimesEachRepeat) {
    double now = 0.0;
    int runs = 0;
    const Measurement m = timeRuns(3, [&] { now += static_cast<double>(++runs); }, [&] { return now; });
    EXPECT_EQ(runs, 4);
    EXPECT_EQ(m.min, 2.0);
    EXPECT_EQ(m.median, 3.0);
    EXPECT_EQ(m.max, 4.0);
}

TEST(BenchExtrapolation, ScalesTheSampleTimeByThePixelCount) {
    EXPECT_DOUBLE_EQ(extrapolateToAllPixels(2.0, 1000, 1000000), 2000.0);
    EXPECT_DOUBLE_EQ(extrapolateToAllPixels(0.5, 250, 250), 0.5);
    EXPECT_EQ(extrapolateToAllPixels(1.0, 0, 100), 0.0);
}

TEST(BenchExtrapolation, SampledPixelsAreDistinctInsideTheImageAndSpreadOverIt) {
    const auto pixels = samplePixels(40, 25, 100);
    EXPECT_EQ(pixels.size(), 100u);
    std::set<std::pair<int, int>> distinct(pixels.begin(), pixels.end());
    EXPECT_EQ(distinct.size(), pixels.size());
    int top = 0;
    for (const auto& [x, y] : pixels) {
        ASSERT_GE(x, 0);
        ASSERT_LT(x, 40);
        ASSERT_GE(y, 0);
        ASSERT_LT(y, 25);
        top += y < 13 ? 1 : 0;
    }
    EXPECT_NEAR(top, 52, 4) << "an even spread puts about half the sample in the top half";
    EXPECT_EQ(samplePixels(7, 3, 1000).size(), 21u) << "a sample larger than the image is the whole image";
}

TEST(BenchImageError, RmseAndPsnrOfKnownDifferencesOnClampedChannels) {
    Image a(2, 2);
    Image b(2, 2);
    EXPECT_EQ(imageRmse(a, b), 0.0);
    EXPECT_TRUE(std::isinf(psnrFromRmse(0.0)));
    b.at(1, 0) = glm::vec3(0.3f, 0.0f, 0.0f);
    EXPECT_NEAR(imageRmse(a, b), std::sqrt(0.09 / 12.0), 1e-7);
    EXPECT_NEAR(psnrFromRmse(0.1), 20.0, 1e-12);
    // Beyond 1 nothing shows in an 8-bit image: 5 and 1 compare equal.
    Image bright(1, 1);
    Image white(1, 1);
    bright.at(0, 0) = glm::vec3(5.0f);
    white.at(0, 0) = glm::vec3(1.0f);
    EXPECT_EQ(imageRmse(bright, white), 0.0);
}

TEST(BenchTableOutput, CsvQuotesCellsWithCommasAndQuotesAndMarkdownHasEveryRow) {
    BenchTable table;
    table.name = "t";
    table.title = "A table";
    table.columns = {"name", "value s"};
    table.rows = {{"plain", "1.5"}, {"a, b", "say \"hi\""}};
    table.notes = {"how it was measured"};
    EXPECT_EQ(table.toCsv(), "name,value s\nplain,1.5\n\"a, b\",\"say \"\"hi\"\"\"\n");
    const std::string markdown = table.toMarkdown();
    EXPECT_NE(markdown.find("## A table\n\n| name | value s |\n|---|---|\n| plain | 1.5 |\n"), std::string::npos)
        << markdown;
    EXPECT_NE(markdown.find("- how it was measured"), std::string::npos);
    EXPECT_EQ(formatNumber(1.23456, 2), "1.23");
    EXPECT_EQ(formatNumber(inf, 2), "inf");
}

TEST(BenchTableOutput, UnknownTableIsAUsageError) {
    try {
        runBenchTable("leafsize", BenchOptions{});
        FAIL() << "no error";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage);
    }
}

// ------------------------------------------------------------------------------------------------
// Bench-side traversal

TEST(BenchTraversal, FlatTreeFindsTheSameHitsAsTheRenderersMesh) {
    const Mesh mesh = makeIcosphere(3, {0.2f, 0.1f, -0.3f}, 1.3f, false, 0);
    const TriangleSoup soup(mesh, TreeSettings{}, false, TriangleTest::watertight);
    const FlatTriangles flat = FlatTriangles::fromMesh(mesh, TreeSettings{});
    Random random(5u, 3u);
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
        const glm::vec3 origin(4.0f * random.nextFloat() - 2.0f, 4.0f * random.nextFloat() - 2.0f, 3.0f);
        const glm::vec3 target(random.nextFloat() - 0.5f, random.nextFloat() - 0.5f, 0.0f);
        const Ray ray{origin, glm::normalize(target - origin)};
        SurfaceHit hit;
        const bool expected = soup.intersect(ray, inf, hit);
        float t = 0.0f;
        ASSERT_EQ(flat.closestHit(ray, inf, t, BoxTest::robust, TriangleTest::watertight), expected) << i;
        if (expected) {
            EXPECT_EQ(t, hit.t) << i;
            ++hits;
        }
    }
    EXPECT_GT(hits, 500);
}

TEST(BenchTraversal, OneLeafTestsEveryTriangleAndATreeFarFewer) {
    const Mesh mesh = makeIcosphere(4, glm::vec3(0.0f), 1.0f, false, 0);
    const FlatTriangles noTree = FlatTriangles::fromMesh(mesh, {1 << 20, AABBoxTree::Builder::midpoint});
    const FlatTriangles tree = FlatTriangles::fromMesh(mesh, {4, AABBoxTree::Builder::sah});
    const Ray ray{{0.05f, 0.03f, 3.0f}, {0.0f, 0.0f, -1.0f}};
    TraversalCounts flatCounts;
    TraversalCounts treeCounts;
    float t1 = 0.0f;
    float t2 = 0.0f;
    ASSERT_TRUE(noTree.closestHit(ray, inf, t1, BoxTest::robust, TriangleTest::watertight, &flatCounts));
    ASSERT_TRUE(tree.closestHit(ray, inf, t2, BoxTest::robust, TriangleTest::watertight, &treeCounts));
    EXPECT_EQ(t1, t2);
    EXPECT_EQ(flatCounts.nodes, 1u);
    EXPECT_EQ(flatCounts.triangles, mesh.triangles.size());
    EXPECT_GT(treeCounts.nodes, 1u);
    EXPECT_LT(treeCounts.triangles * 20, mesh.triangles.size());
    EXPECT_EQ(treeCounts.rays, 1u);
    EXPECT_EQ(treeCounts.hits, 1u);
}

// The leak counter of the intersector table: on every closed mesh of the hard-case suite, the
// watertight test lets no probe ray through, in the renderer's mesh and in the bench walk; and the
// same counter does find the leaks of a mesh with a hole, so a 0 means something.
TEST(BenchLeakCounter, WatertightLeaksNoProbeRayOnClosedMeshesAndAHoleIsFound) {
    std::uint64_t seed = 1;
    for (const ClosedMeshCase& c : closedMeshCases()) {
        const std::vector<Ray> rays = closedMeshProbeRays(c.mesh, c.interior, 3000, seed++);
        ASSERT_EQ(rays.size(), 3000u);
        const TriangleSoup soup(c.mesh, TreeSettings{}, false, TriangleTest::watertight);
        const FlatTriangles flat = FlatTriangles::fromMesh(c.mesh, TreeSettings{});
        int leaks = 0;
        int flatLeaks = 0;
        int zeroComponents = 0;
        for (const Ray& ray : rays) {
            SurfaceHit hit;
            leaks += soup.intersect(ray, inf, hit) ? 0 : 1;
            float t = 0.0f;
            flatLeaks += flat.closestHit(ray, inf, t, BoxTest::robust, TriangleTest::watertight) ? 0 : 1;
            zeroComponents += (ray.direction.x == 0.0f || ray.direction.y == 0.0f || ray.direction.z == 0.0f) ? 1 : 0;
        }
        EXPECT_EQ(leaks, 0) << c.name;
        EXPECT_EQ(flatLeaks, 0) << c.name;
        EXPECT_GT(zeroComponents, 50) << c.name;
    }

    Mesh holed = makeIcosphere(2, glm::vec3(0.0f), 1.0f, false, 0);
    holed.triangles.erase(holed.triangles.begin());
    holed.materials.pop_back();
    const TriangleSoup soup(holed, TreeSettings{}, false, TriangleTest::watertight);
    int leaks = 0;
    for (const Ray& ray : closedMeshProbeRays(holed, glm::vec3(0.0f), 20000, 9)) {
        SurfaceHit hit;
        leaks += soup.intersect(ray, inf, hit) ? 0 : 1;
    }
    EXPECT_GT(leaks, 0);
}

// ------------------------------------------------------------------------------------------------
// The command line

namespace fs = std::filesystem;

// Runs tessera in a fresh folder holding `sceneText` as scene.json; returns the exit code, the
// output and the CSV it wrote to table.csv (empty if none).
int runBench(const std::string& arguments, const std::string& sceneText, std::string& out, std::string& csv,
             const std::string& sceneName = "scene.json") {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path folder =
        fs::temp_directory_path() / ("tessera-BenchTest-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(folder);
    fs::create_directories(folder);
    std::ofstream(folder / sceneName) << sceneText;
    const fs::path capture = folder / "output.txt";
    const std::string command = "cd '" + folder.string() + "' && XDG_CACHE_HOME='" + (folder / "cache").string() +
                                "' '" + TESSERA_BINARY + "' " + arguments + " > '" + capture.string() +
                                "' 2>&1 < /dev/null";
    const int status = std::system(command.c_str());
    const auto read = [](const fs::path& path) {
        std::ifstream in(path);
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    };
    out = read(capture);
    csv = fs::exists(folder / "table.csv") ? read(folder / "table.csv") : std::string();
    fs::remove_all(folder);
    return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const char* const mirrorAndGlassScene = R"({
  "camera": {"eye": [0, 1, 4], "look_at": [0, 0.5, 0], "fov": 40},
  "image": {"width": 32, "height": 24},
  "materials": {"mirror": {"reflectivity": 0.9}, "glass": {"transparency": 0.9, "ior": 1.5}},
  "lights": [{"position": [2, 4, 3], "intensity": 20}],
  "objects": [{"type": "plane"}, {"type": "sphere", "center": [-0.6, 0.5, 0], "radius": 0.5, "material": "mirror"},
              {"type": "icosphere", "subdivisions": 2, "center": [0.6, 0.5, 0], "radius": 0.5, "material": "glass"}]
})";

TEST(BenchCommandLine, DepthTableWritesOneCsvRowPerDepthAndItsErrorFallsTowardTheReference) {
    std::string out;
    std::string csv;
    ASSERT_EQ(runBench("bench depth --scene scene.json --quick --threads 2 --csv table.csv", mirrorAndGlassScene, out,
                       csv),
              0)
        << out;
    EXPECT_NE(out.find("## Recursion depth"), std::string::npos) << out;
    std::istringstream lines(csv);
    std::string line;
    std::getline(lines, line);
    EXPECT_EQ(line, "max depth,render s,render s min,render s max,rays per pixel,rmse,psnr db");
    std::vector<double> rmse;
    while (std::getline(lines, line)) {
        std::vector<std::string> cells;
        std::stringstream row(line);
        for (std::string cell; std::getline(row, cell, ',');) {
            cells.push_back(cell);
        }
        ASSERT_EQ(cells.size(), 7u) << line;
        rmse.push_back(std::stod(cells[5]));
    }
    ASSERT_EQ(rmse.size(), 11u);  // depths 0, 1, 2, 3, 4, 5, 6, 8, 10, 12, 16
    EXPECT_GT(rmse.front(), 0.0) << "depth 0 loses the mirror and the glass";
    EXPECT_LT(rmse.back(), rmse.front());
}

TEST(BenchCommandLine, LoadTableTimesEachStepOfAnObjsLoadBesideTinyobjloader) {
    std::string obj;
    const int cells = 20;
    for (int z = 0; z <= cells; ++z) {
        for (int x = 0; x <= cells; ++x) {
            obj += "v " + std::to_string(x) + " " + std::to_string((x * z) % 3) + " " + std::to_string(z) + "\n";
        }
    }
    for (int z = 0; z < cells; ++z) {
        for (int x = 0; x < cells; ++x) {
            const int a = z * (cells + 1) + x + 1;
            obj += "f " + std::to_string(a) + " " + std::to_string(a + cells + 1) + " " + std::to_string(a + cells + 2) +
                   " " + std::to_string(a + 1) + "\n";
        }
    }
    std::string out;
    std::string csv;
    ASSERT_EQ(runBench("bench load mesh.obj --repeats 1 --threads 1", obj, out, csv, "mesh.obj"), 0) << out;
    EXPECT_NE(out.find("## Loading mesh.obj"), std::string::npos) << out;
    EXPECT_NE(out.find("800 triangles, 441 vertices"), std::string::npos) << out;
    for (const char* step : {"| tinyobjloader LoadObj alone", "| tessera loadObj:", "| tree build of that mesh",
                             "whole load, no cache", "written to the mesh cache", "read from the mesh cache"}) {
        EXPECT_NE(out.find(step), std::string::npos) << step << "\n" << out;
    }
    ASSERT_EQ(runBench("bench load mesh.obj --repeats 1 --no-cache", obj, out, csv, "mesh.obj"), 0) << out;
    EXPECT_NE(out.find("whole load, no cache"), std::string::npos) << out;
    EXPECT_EQ(out.find("mesh cache"), std::string::npos) << out;
    EXPECT_EQ(runBench("bench load missing.obj", obj, out, csv, "mesh.obj"), 3) << out;
    EXPECT_NE(out.find("missing.obj"), std::string::npos) << out;
}

TEST(BenchCommandLine, AMissingSceneIsAnInputErrorAndAnUnknownTableAUsageError) {
    std::string out;
    std::string csv;
    EXPECT_EQ(runBench("bench builder --scene missing.json --quick", "{}", out, csv), 3) << out;
    EXPECT_NE(out.find("missing.json"), std::string::npos) << out;
    EXPECT_EQ(runBench("bench leafsize --quick", "{}", out, csv), 2) << out;
    EXPECT_EQ(runBench("bench spp --scene scene.json --csv /nonexistent-folder/table.csv", mirrorAndGlassScene, out,
                       csv),
              2)
        << out;
}

}  // namespace
}  // namespace tessera
