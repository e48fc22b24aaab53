#pragma once

#include "tessera/bench/Bench.hpp"
#include "tessera/core/Image.hpp"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace tessera {

// The tables of `make bench` (issue 7): each can run alone (`tessera bench leaf-size`, ...), and
// `tessera bench all` runs every one and writes docs/bench/. Every timing is the median, minimum and
// maximum of `repeats` runs after one warm-up run.

struct BenchOptions {
    std::string scene = "scenes/bench/kitchen.json";  // --scene: the scene most tables measure
    std::string icosphereScene = "scenes/bench/icosphere7.json";  // the second scene of the rays table
    std::string areaLightScene = "scenes/cornell-area.json";  // the scene of the light-samples table
    bool quick = false;  // --quick: 3 repeats instead of 5, smaller images, fewer probe rays
    int threads = 0;     // 0: every core

    int repeats() const { return quick ? 3 : 5; }
    // For the tables whose single runs take seconds at full size (the leaf-size renders, tile size,
    // threads, spp): 3, the least the issue allows, so that `make bench` stays under 15 minutes on
    // 2 cores.
    int heavyRepeats() const { return 3; }
    // The side of the square image of the leaf-size, tile-size, threads and builder tables: the
    // report's 1000 x 1000, or 250 x 250 with --quick.
    int imageSide() const { return quick ? 250 : 1000; }
};

// A table as text cells: the column names (CSV headers, with units), rows, and notes that say how
// it was measured.
struct BenchTable {
    std::string name;   // the subcommand and the file stem: "leaf-size"
    std::string title;  // "Leaf size (the report's Table 1)"
    std::vector<std::string> columns;
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> notes;

    std::string toMarkdown() const;
    // RFC 4180: cells holding a comma, a quote or a line break are quoted, quotes doubled.
    std::string toCsv() const;
};

// The table names in the order `bench all` runs them.
const std::vector<std::string>& benchTableNames();

// Runs one table by name; throws a usage Error for an unknown name and an input Error for a scene
// that cannot be loaded.
BenchTable runBenchTable(const std::string& name, const BenchOptions& options);

// `tessera bench all`: every table, then into `folder`: results.md (machine at the top), one CSV
// per table, gnuplot scripts and their PNG plots. Progress goes to stderr. `command` is recorded.
void runAllBenchTables(const BenchOptions& options, const std::string& folder, const std::string& command);

// --- The table machinery, exposed for tests ---------------------------------------------------

// `run` once as a warm-up, then `repeats` (>= 1) timed runs: their median, minimum and maximum in
// seconds. `clock` returns seconds; the default is std::chrono::steady_clock.
Measurement timeRuns(int repeats, const std::function<void()>& run,
                     const std::function<double()>& clock = {});

// The time of all pixels from the time of a sample of them, assuming each pixel costs the sample's
// average: sampleSeconds * totalPixels / sampledPixels.
double extrapolateToAllPixels(double sampleSeconds, std::size_t sampledPixels, std::size_t totalPixels);

// About `count` pixels of a width x height image spread evenly over it: every k-th pixel in row
// order, k = ceil(width * height / count), starting at k / 2. All pixels when count >= width * height.
std::vector<std::pair<int, int>> samplePixels(int width, int height, std::size_t count);

// Root-mean-square difference of two images of one size over every channel, with each channel
// clamped to [0, 1] first (the range an 8-bit image shows), and the PSNR in dB for a peak of 1
// (infinite for identical images).
double imageRmse(const Image& image, const Image& reference);
double psnrFromRmse(double rmse);

// Fixed-point text for a table cell ("12.35"); "inf" and "nan" for those.
std::string formatNumber(double value, int decimals);

}  // namespace tessera
