#include "tessera/bench/BenchTables.hpp"

#include "tessera/core/Isa.hpp"

#include "tessera/bench/EffectsBench.hpp"
#include "tessera/io/AtomicFile.hpp"
#ifdef TESSERA_HAVE_EMBREE
#include "tessera/bench/EmbreeBench.hpp"
#endif
#include "tessera/bench/ClosedMeshes.hpp"
#include "tessera/bench/TraversalProbe.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>

#ifndef TESSERA_BUILD_TYPE
#define TESSERA_BUILD_TYPE "unknown"
#endif
#ifndef TESSERA_CXX_FLAGS
#define TESSERA_CXX_FLAGS "unknown"
#endif

namespace tessera {

// ------------------------------------------------------------------------------------------------
// Machinery

std::string BenchTable::toMarkdown() const {
    std::string text = "## " + title + "\n\n|";
    for (const std::string& column : columns) {
        text += " " + column + " |";
    }
    text += "\n|";
    for (std::size_t i = 0; i < columns.size(); ++i) {
        text += "---|";
    }
    text += "\n";
    for (const auto& row : rows) {
        text += "|";
        for (const std::string& cell : row) {
            text += " " + cell + " |";
        }
        text += "\n";
    }
    if (!notes.empty()) {
        text += "\n";
        for (const std::string& note : notes) {
            text += "- " + note + "\n";
        }
    }
    return text;
}

std::string BenchTable::toCsv() const {
    const auto cell = [](const std::string& value) {
        if (value.find_first_of(",\"\n\r") == std::string::npos) {
            return value;
        }
        std::string quoted = "\"";
        for (const char c : value) {
            quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        }
        return quoted + "\"";
    };
    const auto line = [&](const std::vector<std::string>& cells) {
        std::string text;
        for (std::size_t i = 0; i < cells.size(); ++i) {
            text += (i > 0 ? "," : "") + cell(cells[i]);
        }
        return text + "\n";
    };
    std::string text = line(columns);
    for (const auto& row : rows) {
        text += line(row);
    }
    return text;
}

Measurement timeRuns(int repeats, const std::function<void()>& run, const std::function<double()>& clock) {
    const std::function<double()> now = clock ? clock : [] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
    run();  // warm-up: caches, page faults, thread start-up
    std::vector<double> seconds;
    for (int i = 0; i < std::max(1, repeats); ++i) {
        const double start = now();
        run();
        seconds.push_back(now() - start);
    }
    return Measurement::of(seconds);
}

double extrapolateToAllPixels(double sampleSeconds, std::size_t sampledPixels, std::size_t totalPixels) {
    return sampledPixels == 0 ? 0.0
                              : sampleSeconds * static_cast<double>(totalPixels) / static_cast<double>(sampledPixels);
}

std::vector<std::pair<int, int>> samplePixels(int width, int height, std::size_t count) {
    const std::size_t total = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const std::size_t stride = count >= total || count == 0 ? 1 : (total + count - 1) / count;
    std::vector<std::pair<int, int>> pixels;
    for (std::size_t i = stride / 2; i < total; i += stride) {
        pixels.emplace_back(static_cast<int>(i % static_cast<std::size_t>(width)),
                            static_cast<int>(i / static_cast<std::size_t>(width)));
    }
    return pixels;
}

double imageRmse(const Image& image, const Image& reference) {
    double sum = 0.0;
    for (int y = 0; y < image.height(); ++y) {
        for (int x = 0; x < image.width(); ++x) {
            for (int c = 0; c < 3; ++c) {
                const double a = std::clamp(static_cast<double>(image.at(x, y)[c]), 0.0, 1.0);
                const double b = std::clamp(static_cast<double>(reference.at(x, y)[c]), 0.0, 1.0);
                sum += (a - b) * (a - b);
            }
        }
    }
    const double n = 3.0 * static_cast<double>(image.width()) * static_cast<double>(image.height());
    return n > 0.0 ? std::sqrt(sum / n) : 0.0;
}

double psnrFromRmse(double rmse) {
    return rmse > 0.0 ? -20.0 * std::log10(rmse) : std::numeric_limits<double>::infinity();
}

std::string formatNumber(double value, int decimals) {
    if (std::isnan(value)) {
        return "nan";
    }
    if (std::isinf(value)) {
        return value > 0.0 ? "inf" : "-inf";
    }
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}

const std::vector<std::string>& benchTableNames() {
    static const std::vector<std::string> names = {"leaf-size", "tile-size",   "threads",     "spp",  "adaptive",
                                                   "light-samples", "depth", "builder", "intersector", "rays",
                                                   "effects", "texture-filter"};
    return names;
}

namespace {

std::string integerText(std::uint64_t value) {
    return std::to_string(value);
}

// Median, min and max as three cells, in the unit `scale` turns seconds into (1e3: ms).
std::vector<std::string> measurementCells(const Measurement& m, double scale, int decimals) {
    return {formatNumber(m.median * scale, decimals), formatNumber(m.min * scale, decimals),
            formatNumber(m.max * scale, decimals)};
}

void append(std::vector<std::string>& row, const std::vector<std::string>& cells) {
    row.insert(row.end(), cells.begin(), cells.end());
}

std::vector<std::string> measurementColumns(const std::string& stem) {
    return {stem, stem + " min", stem + " max"};
}

std::string timingNote(const BenchOptions& options) {
    return "each time: median (min, max) of " + std::to_string(options.repeats()) +
           " runs after one warm-up run, " +
           std::to_string(options.threads > 0 ? options.threads : omp_get_max_threads()) + " threads";
}

// A scene loaded for a table, with its image set to side x side (or as the file says for side 0),
// the tree options applied, and the effects the file asks for.
struct LoadedScene {
    SceneDescription description;
    RenderSettings settings;
};

LoadedScene loadForBench(const std::string& path, const LoadOptions& load, int threads, int side) {
    LoadedScene loaded{loadSceneFile(path, load), {}};
    loaded.settings = loaded.description.render;
    if (side > 0) {
        loaded.settings.width = side;
        loaded.settings.height = side;
    }
    loaded.settings.threads = threads;
    validateRenderSettings(loaded.settings, SettingsOrigin::commandLine, path);
    return loaded;
}

Renderer makeRenderer(const LoadedScene& loaded, const RenderSettings& settings) {
    const SceneDescription& d = loaded.description;
    return Renderer(d.scene, d.camera, settings, analyzeEffects(d.scene, settings, d.effects));
}

// Renders with `settings`: the timing of `repeats` renders after a warm-up, and the last result.
Measurement timeRenders(const LoadedScene& loaded, const RenderSettings& settings, int repeats,
                        RenderResult* last) {
    const Renderer renderer = makeRenderer(loaded, settings);
    return timeRuns(repeats, [&] {
        RenderResult result = renderer.render();
        if (last != nullptr) {
            *last = std::move(result);
        }
    });
}

int threadCount(const BenchOptions& options) {
    return options.threads > 0 ? options.threads : omp_get_max_threads();
}

// The reference of an error table: the scene rendered once with `settings` (many samples, a deep
// max depth, ...); with `newSeed` the seed is moved on, so that its samples are independent of the
// estimates'.
Image referenceImage(const LoadedScene& loaded, RenderSettings settings, bool newSeed) {
    if (newSeed) {
        settings.seed = loaded.settings.seed + 1;
    }
    return makeRenderer(loaded, settings).render().image;
}

// One row of an error table: the render's time (`repeats` runs after a warm-up), its last result,
// and its RMSE against the reference.
struct MeasuredRender {
    Measurement render;
    RenderResult result;
    double rmse = 0.0;
};

MeasuredRender measureAgainst(const LoadedScene& loaded, const RenderSettings& settings, int repeats,
                              const Image& reference) {
    MeasuredRender measured;
    measured.render = timeRenders(loaded, settings, repeats, &measured.result);
    measured.rmse = imageRmse(measured.result.image, reference);
    return measured;
}

// The error cells of a row: RMSE and PSNR.
std::vector<std::string> errorCells(double rmse, int decimals = 5) {
    return {formatNumber(rmse, decimals), formatNumber(psnrFromRmse(rmse), 2)};
}

// The renderer's radiance through the centers of `pixels`, spread over threads as the renderer's
// tiles are (dynamic schedule).
void renderPixelCenters(const Renderer& renderer, const std::vector<std::pair<int, int>>& pixels, int threads) {
    const auto count = static_cast<long long>(pixels.size());
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (long long i = 0; i < count; ++i) {
        const auto [x, y] = pixels[static_cast<std::size_t>(i)];
        RayCounters rays;
        const Ray ray = renderer.camera().generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
        static_cast<void>(renderer.radiance(ray, 0, rays));  // the time is what is measured
    }
}

// Nodes entered and triangles tested per pixel-center primary ray in one tree over all the scene's
// triangles (FlatTriangles), over a sample of about `rayCount` pixels.
TraversalCounts visitsPerPrimaryRay(const FlatTriangles& flat, const LoadedScene& loaded, std::size_t rayCount,
                                    int threads) {
    const Camera camera(loaded.description.camera, loaded.settings.width, loaded.settings.height);
    const auto pixels = samplePixels(loaded.settings.width, loaded.settings.height, rayCount);
    TraversalCounts total;
    const auto count = static_cast<long long>(pixels.size());
#pragma omp parallel num_threads(threads)
    {
        TraversalCounts mine;
#pragma omp for schedule(dynamic, 64)
        for (long long i = 0; i < count; ++i) {
            const auto [x, y] = pixels[static_cast<std::size_t>(i)];
            float t = 0.0f;
            flat.closestHit(camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f),
                            std::numeric_limits<float>::infinity(), t, BoxTest::robust, TriangleTest::watertight,
                            &mine);
        }
#pragma omp critical
        total.add(mine);
    }
    return total;
}

TreeSettings treeOf(const LoadedScene& loaded, const LoadOptions& load) {
    TreeSettings tree = loaded.description.tree;
    if (load.maxLeafSize) tree.maxLeafSize = *load.maxLeafSize;
    if (load.builder) tree.builder = *load.builder;
    return tree;
}

// Nodes of a tree, without the padding node that is never referenced.
std::size_t nodeCount(const AABBoxTree& tree) {
    const std::size_t stored = tree.nodes().size();
    return stored > AABBoxTree::paddingNode ? stored - 1 : stored;
}

std::string builderName(AABBoxTree::Builder builder) {
    return builder == AABBoxTree::Builder::sah ? "sah" : "midpoint";
}

// ------------------------------------------------------------------------------------------------
// 1. Leaf size (Table 1 and Figure 3 of the report)

BenchTable leafSizeTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "leaf-size";
    table.title = "Leaf size (the report's Table 1 and Figure 3)";
    table.columns = {"leaf size"};
    append(table.columns, measurementColumns("build ms"));
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"sah cost", "nodes", "nodes per ray", "triangles per ray", "render measured on"});
    const int threads = threadCount(options);
    const int side = options.imageSide();
    const std::size_t visitRays = options.quick ? 10000 : 40000;
    for (int leaf = 2; leaf <= 256; leaf *= 2) {
        LoadOptions load;
        load.maxLeafSize = leaf;
        load.builder = AABBoxTree::Builder::midpoint;
        const Measurement build = measureSceneBuilds(options.scene, options.repeats(), load);
        const LoadedScene loaded = loadForBench(options.scene, load, threads, side);
        RenderSettings settings = loaded.settings;
        settings.spp = 1;
        settings.sampling = Sampling::regular;
        const Measurement render = timeRenders(loaded, settings, options.heavyRepeats(), nullptr);
        const FlatTriangles flat = FlatTriangles::fromScene(loaded.description.scene, treeOf(loaded, load));
        const TraversalCounts visits = visitsPerPrimaryRay(flat, loaded, visitRays, threads);
        std::vector<std::string> row = {std::to_string(leaf)};
        append(row, measurementCells(build, 1e3, 1));
        append(row, measurementCells(render, 1.0, 3));
        append(row, {formatNumber(flat.tree().sahCost(), 2), integerText(nodeCount(flat.tree())),
                     formatNumber(visits.nodesPerRay(), 1), formatNumber(visits.trianglesPerRay(), 1),
                     "all " + std::to_string(side * side) + " pixels"});
        table.rows.push_back(row);
    }
    // No tree: the midpoint builder with a leaf larger than any mesh makes each mesh one leaf.
    {
        LoadOptions load;
        load.maxLeafSize = 1 << 20;
        load.builder = AABBoxTree::Builder::midpoint;
        const Measurement build = measureSceneBuilds(options.scene, options.repeats(), load);
        const LoadedScene loaded = loadForBench(options.scene, load, threads, side);
        RenderSettings settings = loaded.settings;
        settings.spp = 1;
        settings.sampling = Sampling::regular;
        const Renderer renderer = makeRenderer(loaded, settings);
        const auto total = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
        const auto pixels = samplePixels(side, side, options.quick ? 200 : 1000);
        const std::vector<std::pair<int, int>> warmUp(pixels.begin(),
                                                      pixels.begin() + static_cast<std::ptrdiff_t>(pixels.size() / 10));
        renderPixelCenters(renderer, warmUp, threads);
        std::vector<double> seconds;
        for (int i = 0; i < 3; ++i) {
            const auto start = std::chrono::steady_clock::now();
            renderPixelCenters(renderer, pixels, threads);
            const double sample = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            seconds.push_back(extrapolateToAllPixels(sample, pixels.size(), total));
        }
        const FlatTriangles flat = FlatTriangles::fromScene(loaded.description.scene, treeOf(loaded, load));
        const TraversalCounts visits = visitsPerPrimaryRay(flat, loaded, options.quick ? 20 : 100, threads);
        std::vector<std::string> row = {"inf (no tree)"};
        append(row, measurementCells(build, 1e3, 1));
        append(row, measurementCells(Measurement::of(seconds), 1.0, 1));
        append(row, {formatNumber(flat.tree().sahCost(), 2), integerText(nodeCount(flat.tree())),
                     formatNumber(visits.nodesPerRay(), 1), formatNumber(visits.trianglesPerRay(), 1),
                     std::to_string(pixels.size()) + " of " + std::to_string(total) + " pixels, extrapolated"});
        table.rows.push_back(row);
    }
    table.notes = {
        "scene " + options.scene + ", " + std::to_string(side) + " x " + std::to_string(side) +
            " pixels, 1 pixel-center sample each, the scene's effects; the report's midpoint builder, for which "
            "the leaf size (the most triangles per leaf, --leaf-size) is the rule that stops splitting. The SAH "
            "builder (tessera's default) treats it as a cap below which cost decides: see the builder table",
        "each build: median (min, max) of " + std::to_string(options.repeats()) +
            " loads of all the scene's trees after a warm-up load; each render: of " +
            std::to_string(options.heavyRepeats()) + " renders after a warm-up render; " +
            std::to_string(threads) + " threads",
        "sah cost, nodes and visits per ray: one tree over all the scene's triangles in world space (the report's "
        "layout), pixel-center primary rays (closest hit) from a sample of " +
            std::to_string(visitRays) + " pixels",
        "inf (no tree): every mesh is a single leaf (midpoint builder, leaf size 2^20), tested triangle by triangle; "
        "the top-level tree over the scene's objects stays. Its render time is measured on an evenly spread sample "
        "of pixels (3 timed passes after a warm-up on a tenth of them) and extrapolated to the whole image by the "
        "pixel count; its visits per ray come from a smaller sample",
    };
    return table;
}

// ------------------------------------------------------------------------------------------------
// 2. Tile size (Table 2) and threads

BenchTable tileSizeTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "tile-size";
    table.title = "Tile size (the report's Table 2)";
    table.columns = {"tile px", "tiles"};
    append(table.columns, measurementColumns("render s"));
    const int side = options.imageSide();
    const LoadedScene loaded = loadForBench(options.scene, {}, threadCount(options), side);
    for (int tile = 8; tile <= 1024; tile *= 2) {
        RenderSettings settings = loaded.settings;
        settings.tileSize = tile;
        const int across = (side + tile - 1) / tile;
        std::vector<std::string> row = {std::to_string(tile), std::to_string(across * across)};
        append(row, measurementCells(timeRenders(loaded, settings, options.heavyRepeats(), nullptr), 1.0, 3));
        table.rows.push_back(row);
    }
    table.notes = {"scene " + options.scene + ", " + std::to_string(side) + " x " + std::to_string(side) +
                       " pixels, the scene's spp, sampling and effects; tiles larger than the image make one tile",
                   "each time: median (min, max) of " + std::to_string(options.heavyRepeats()) +
                       " renders after a warm-up render, " + std::to_string(threadCount(options)) + " threads"};
    return table;
}

BenchTable threadsTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "threads";
    table.title = "Threads";
    table.columns = {"threads"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"speed-up", "efficiency"});
    const int side = options.imageSide();
    const int cores = options.threads > 0 ? options.threads : omp_get_num_procs();
    const LoadedScene loaded = loadForBench(options.scene, {}, 1, side);
    double single = 0.0;
    for (int threads = 1; threads <= cores; ++threads) {
        RenderSettings settings = loaded.settings;
        settings.threads = threads;
        const Measurement render = timeRenders(loaded, settings, options.heavyRepeats(), nullptr);
        if (threads == 1) {
            single = render.median;
        }
        const double speedUp = render.median > 0.0 ? single / render.median : 0.0;
        std::vector<std::string> row = {std::to_string(threads)};
        append(row, measurementCells(render, 1.0, 3));
        append(row, {formatNumber(speedUp, 2), formatNumber(speedUp / threads, 2)});
        table.rows.push_back(row);
    }
    table.notes = {"scene " + options.scene + ", " + std::to_string(side) + " x " + std::to_string(side) +
                       " pixels, tile " + std::to_string(loaded.settings.tileSize) +
                       "; speed-up = time on 1 thread / time, efficiency = speed-up / threads",
                   "each time: median (min, max) of " + std::to_string(options.heavyRepeats()) +
                       " runs after one warm-up run; 1 to " + std::to_string(cores) + " threads (the machine's " +
                       std::to_string(omp_get_num_procs()) + " logical cores)"};
    return table;
}

// ------------------------------------------------------------------------------------------------
// 3. Samples per pixel, 4. recursion depth

BenchTable sppTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "spp";
    table.title = "Samples per pixel: jittered grid, regular grid and pure random sampling";
    table.columns = {"sampling", "spp"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"rmse", "psnr db"});
    const int side = options.quick ? 48 : 128;
    const int referenceSpp = 1024;
    const int repeats = options.heavyRepeats();
    const LoadedScene loaded = loadForBench(options.scene, {}, threadCount(options), side);
    RenderSettings referenceSettings = loaded.settings;
    referenceSettings.spp = referenceSpp;
    referenceSettings.sampling = Sampling::jittered;
    const Image reference = referenceImage(loaded, referenceSettings, true);
    for (const Sampling sampling : {Sampling::jittered, Sampling::regular, Sampling::random}) {
        for (const int spp : {1, 4, 9, 16, 25, 64}) {
            RenderSettings settings = loaded.settings;
            settings.spp = spp;
            settings.sampling = sampling;
            const MeasuredRender measured = measureAgainst(loaded, settings, repeats, reference);
            std::vector<std::string> row = {samplingName(sampling), std::to_string(spp)};
            append(row, measurementCells(measured.render, 1.0, 4));
            append(row, errorCells(measured.rmse));
            table.rows.push_back(row);
        }
    }
    table.notes = {"scene " + options.scene + " at " + std::to_string(side) + " x " + std::to_string(side) +
                       " pixels; error against a " + std::to_string(referenceSpp) +
                       "-spp jittered render of the same scene with another seed, over every channel of every pixel "
                       "clamped to [0, 1]; PSNR for a peak of 1",
                   "jittered: one random point in each of the n x n cells; regular: the cell centers (--no-jitter); "
                   "random: n x n uniform points over the pixel. At 1 spp all three take the pixel center",
                   "each time: median (min, max) of " + std::to_string(repeats) +
                       " runs after one warm-up run, " + std::to_string(threadCount(options)) + " threads"};
    return table;
}

// Light samples per shading point: the area lights' accuracy knob, as spp is the pixel's.
BenchTable lightSamplesTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "light-samples";
    table.title = "Light samples per shading point: soft shadows of area lights, time against error";
    table.columns = {"light samples"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"area shadow rays", "rmse", "psnr db"});
    const int side = options.quick ? 48 : 128;
    const int referenceSamples = maxLightSamples;
    const int repeats = options.heavyRepeats();
    const LoadedScene loaded = loadForBench(options.areaLightScene, {}, threadCount(options), side);
    // One sample at each pixel center, so that the light samples are the only noise.
    RenderSettings base = loaded.settings;
    base.spp = 1;
    RenderSettings referenceSettings = base;
    referenceSettings.lightSamples = referenceSamples;
    const Image reference = referenceImage(loaded, referenceSettings, true);
    for (const int samples : {1, 4, 9, 16, 64, 256}) {
        RenderSettings settings = base;
        settings.lightSamples = samples;
        const MeasuredRender measured = measureAgainst(loaded, settings, repeats, reference);
        std::vector<std::string> row = {std::to_string(samples)};
        append(row, measurementCells(measured.render, 1.0, 4));
        append(row, {integerText(measured.result.rays.areaShadow)});
        append(row, errorCells(measured.rmse));
        table.rows.push_back(row);
    }
    table.notes = {"scene " + options.areaLightScene + " at " + std::to_string(side) + " x " + std::to_string(side) +
                       " pixels, 1 sample per pixel (its center); error against a " + std::to_string(referenceSamples) +
                       "-light-sample render of the same scene with another seed, over every channel of every pixel "
                       "clamped to [0, 1]; PSNR for a peak of 1",
                   "each shading point draws an n x n jittered grid of points over the emitters' area, one area "
                   "shadow ray each (render.light_samples, --light-samples)",
                   "each time: median (min, max) of " + std::to_string(repeats) + " runs after one warm-up run, " +
                       std::to_string(threadCount(options)) + " threads"};
    return table;
}

// ------------------------------------------------------------------------------------------------
// 3b. Adaptive against uniform supersampling (issue 17)

// The thresholds of the adaptive rows (of errorPerSample, s / (n^1.5 sqrt(c))), from a light touch
// to a heavy one: with the neighbour test (the default contrast) and rounds that double the samples,
// 0.015 to 0.0025 come near uniform 16's error at the bench's scenes, 0.0006 to 0.00007 near uniform
// 64's (a pixel's n^1.5 / n = sqrt(n) is 2 at its first decision and 4 to 8 where uniform 64's
// error is reached, so these are the thresholds of s / n before adaptive19 over 2 to 8; the cost c,
// a pixel's rays per camera sample, 1 to 10 in these scenes, lowers them by sqrt(c) again). Steps of
// about sqrt(2): the target rows are those of the fewest rays at the error, which a coarse grid
// overshoots (with 0.04, 0.02 and 0.01 alone under s / n, scenes/default.json reached uniform 16's
// error at 0.02 with 0.51 of its rays, where between 0.04 and 0.02 0.42 would do).
const std::vector<float>& adaptiveThresholds() {
    static const std::vector<float> thresholds = {0.015f,  0.01f,  0.007f,   0.005f,  0.0035f, 0.0025f, 0.0018f,
                                                  0.0012f, 0.0009f, 0.0006f, 0.00045f, 0.0003f, 0.0002f, 0.00015f,
                                                  0.0001f, 0.00007f};
    return thresholds;
}

// The adaptive rows' most samples per pixel: above uniform 64's, which a pixel must be able to
// pass for adaptive sampling to reach uniform 64's error in less time.
constexpr int adaptiveMaxSpp = 256;

const std::vector<int>& uniformSppSteps() {
    static const std::vector<int> steps = {1, 4, 9, 16, 25, 36, 49, 64};
    return steps;
}

// The scenes of the adaptive table: the four, with the kitchen from --scene.
std::vector<std::string> adaptiveScenes(const BenchOptions& options) {
    return {"scenes/default.json", "scenes/cornell.json", "scenes/textured.json", options.scene};
}

BenchTable adaptiveTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "adaptive";
    table.title = "Adaptive against uniform supersampling: error for the time";
    table.columns = {"scene", "sampling", "spp or threshold"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"mean spp", "rmse", "psnr db", "rays"});
    const int side = options.quick ? 64 : 128;
    const int referenceSpp = 1024;
    const int repeats = options.heavyRepeats();
    AdaptiveSampling adaptive;  // image.adaptive's defaults, max_spp and the threshold set per row
    adaptive.on = true;
    adaptive.maxSpp = adaptiveMaxSpp;
    const std::string adaptiveName =
        "adaptive " + std::to_string(adaptive.minSpp) + "-" + std::to_string(adaptiveMaxSpp);
    std::vector<std::string> targets;
    for (const std::string& scene : adaptiveScenes(options)) {
        const LoadedScene loaded = loadForBench(scene, {}, threadCount(options), side);
        RenderSettings uniformSettings = loaded.settings;
        uniformSettings.adaptive.on = false;
        uniformSettings.sampling = Sampling::jittered;
        RenderSettings referenceSettings = uniformSettings;
        referenceSettings.spp = referenceSpp;
        const Image reference = referenceImage(loaded, referenceSettings, true);
        struct Point {
            double seconds;
            double rmse;
            double rays;  // all kinds, one render's: the cost the machine's load does not change
        };
        std::map<int, Point> uniform;
        std::vector<std::pair<float, Point>> adaptivePoints;
        const auto measure = [&](const RenderSettings& settings, const std::string& sampling, const std::string& knob) {
            const MeasuredRender measured = measureAgainst(loaded, settings, repeats, reference);
            std::vector<std::string> row = {scene, sampling, knob};
            append(row, measurementCells(measured.render, 1.0, 4));
            append(row, {formatNumber(measured.result.samples.mean(), 2)});
            append(row, errorCells(measured.rmse));
            const auto rays = static_cast<double>(measured.result.rays.total());
            row.push_back(std::to_string(measured.result.rays.total()));
            table.rows.push_back(row);
            return Point{measured.render.median, measured.rmse, rays};
        };
        for (const int spp : uniformSppSteps()) {
            RenderSettings settings = uniformSettings;
            settings.spp = spp;
            uniform[spp] = measure(settings, "uniform", std::to_string(spp));
        }
        for (const float threshold : adaptiveThresholds()) {
            RenderSettings settings = uniformSettings;
            settings.adaptive = adaptive;
            settings.adaptive.threshold = threshold;
            adaptivePoints.emplace_back(threshold, measure(settings, adaptiveName, formatNumber(threshold, 5)));
        }
        // The target: the cheapest adaptive row with at most the error of uniform 16 (and 64) spp,
        // its time as a share of that uniform render's.
        for (const int spp : {16, 64}) {
            const Point goal = uniform[spp];
            const std::pair<float, Point>* best = nullptr;
            for (const auto& point : adaptivePoints) {
                if (point.second.rmse <= goal.rmse && (best == nullptr || point.second.seconds < best->second.seconds)) {
                    best = &point;
                }
            }
            targets.push_back(scene + ", uniform " + std::to_string(spp) + " spp (rmse " + formatNumber(goal.rmse, 5) +
                              ", " + formatNumber(goal.seconds, 4) + " s): " +
                              (best == nullptr ? std::string("no adaptive row reaches its error")
                                               : "threshold " + formatNumber(best->first, 5) + " reaches it in " +
                                                     formatNumber(100.0 * best->second.seconds / goal.seconds, 0) +
                                                     " % of its time and " +
                                                     formatNumber(100.0 * best->second.rays / goal.rays, 0) +
                                                     " % of its rays"));
        }
    }
    table.notes = {"each scene at " + std::to_string(side) + " x " + std::to_string(side) + " pixels; error against a " +
                       std::to_string(referenceSpp) +
                       "-spp uniform jittered render of the same scene with another seed, over every channel of every "
                       "pixel clamped to [0, 1]; PSNR for a peak of 1",
                   "uniform: the jittered n x n grid; " + adaptiveName + ": the first " + std::to_string(adaptive.minSpp) +
                       " samples of each pixel's Owen-scrambled Sobol sequence, doubled (" +
                       std::to_string(2 * adaptive.minSpp) + ", " + std::to_string(4 * adaptive.minSpp) + ", ..., " +
                       std::to_string(adaptiveMaxSpp) +
                       ") while the standard deviation of the pixel's samples (clamped to [0, 1]) over their count to "
                       "the power 1.5 and the square root of their mean rays per sample c, s / (n^1.5 sqrt(c)), is "
                       "above the threshold (s^2 the sample variance moderated by the mean of the 8 neighbours' first-round variances, counted as " +
                       std::to_string(adaptive.minSpp - 1) + " degrees of freedom), or once where the mean of its first " +
                       std::to_string(adaptive.minSpp) + " samples differs from a neighbour's by more than the default contrast " +
                       formatNumber(adaptive.contrast, 2) + "; textures looked up over the 16 x 16 grid's ray cones "
                   "(each pixel's first round traced once, its neighbours' read by the tile beside it; mean spp "
                   "counts each pixel's samples, rays every ray of one render)",
                   "targets (issue 17: uniform 16's error in <= 50 % of its time, uniform 64's in <= 35 %):"};
    for (const std::string& target : targets) {
        table.notes.push_back("  " + target);
    }
    table.notes.push_back(timingNote(options));
    return table;
}

// ------------------------------------------------------------------------------------------------
// 3c. Texture filtering (issue 17)

// The scenes of the texture-filtering table: a plane receding to the horizon, and every map kind.
const std::vector<std::string>& textureFilterScenes() {
    static const std::vector<std::string> scenes = {"scenes/bench/receding-plane.json", "scenes/textured.json"};
    return scenes;
}

BenchTable textureFilterTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "texture-filter";
    table.title = "Texture filtering: bilinear lookups against trilinear mip-map lookups over ray cones";
    table.columns = {"scene", "filter", "spp"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"rmse", "psnr db"});
    const int side = options.quick ? 64 : 128;
    const int referenceSpp = 1024;
    const int repeats = options.heavyRepeats();
    std::vector<std::string> targets;
    for (const std::string& scene : textureFilterScenes()) {
        const LoadedScene loaded = loadForBench(scene, {}, threadCount(options), side);
        RenderSettings base = loaded.settings;
        base.adaptive.on = false;
        base.sampling = Sampling::jittered;
        // The truth is the pixel's mean of point lookups: many samples, each bilinear at full resolution.
        RenderSettings referenceSettings = base;
        referenceSettings.spp = referenceSpp;
        referenceSettings.textureFilter = TextureFilter::bilinear;
        const Image reference = referenceImage(loaded, referenceSettings, true);
        std::map<std::pair<TextureFilter, int>, MeasuredRender> rows;
        for (const TextureFilter filter : allTextureFilters) {
            for (const int spp : {1, 4, 16}) {
                RenderSettings settings = base;
                settings.spp = spp;
                settings.textureFilter = filter;
                MeasuredRender& measured = rows[{filter, spp}] = measureAgainst(loaded, settings, repeats, reference);
                std::vector<std::string> row = {scene, textureFilterName(filter), std::to_string(spp)};
                append(row, measurementCells(measured.render, 1.0, 4));
                append(row, errorCells(measured.rmse));
                table.rows.push_back(row);
            }
        }
        const MeasuredRender& trilinear1 = rows[{TextureFilter::trilinear, 1}];
        const MeasuredRender& bilinear1 = rows[{TextureFilter::bilinear, 1}];
        const MeasuredRender& bilinear16 = rows[{TextureFilter::bilinear, 16}];
        targets.push_back(scene + ": trilinear 1 spp rmse " + formatNumber(trilinear1.rmse, 5) +
                          (trilinear1.rmse < bilinear16.rmse ? " < " : " >= ") + "bilinear 16 spp's " +
                          formatNumber(bilinear16.rmse, 5) + ", in " +
                          formatNumber(100.0 * trilinear1.render.median / bilinear1.render.median, 0) +
                          " % of bilinear 1 spp's time");
    }
    table.notes = {"each scene at " + std::to_string(side) + " x " + std::to_string(side) + " pixels, jittered; error against a " +
                       std::to_string(referenceSpp) +
                       "-spp bilinear render of the same scene with another seed (the pixel's mean of point lookups), "
                       "over every channel of every pixel clamped to [0, 1]; PSNR for a peak of 1",
                   "bilinear: the four texels of level 0 around the hit; trilinear: the two mip-map levels around "
                   "log2 of the footprint in texels, the footprint from the sample's ray cone (the pixel's spread "
                   "angle over the grid side), carried through mirror and glass",
                   "targets (issue 17: on the receding plane, trilinear at 1 spp below bilinear 16 spp's error, for "
                   "<= 115 % of bilinear 1 spp's time):"};
    for (const std::string& target : targets) {
        table.notes.push_back("  " + target);
    }
    table.notes.push_back(timingNote(options));
    return table;
}

BenchTable depthTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "depth";
    table.title = "Recursion depth";
    table.columns = {"max depth"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"rays per pixel", "rmse", "psnr db"});
    const int side = options.quick ? 120 : 300;
    const int referenceDepth = 32;
    const LoadedScene loaded = loadForBench(options.scene, {}, threadCount(options), side);
    RenderSettings referenceSettings = loaded.settings;
    referenceSettings.maxDepth = referenceDepth;
    const Image reference = referenceImage(loaded, referenceSettings, false);  // the same samples, deeper
    for (const int depth : {0, 1, 2, 3, 4, 5, 6, 8, 10, 12, 16}) {
        RenderSettings settings = loaded.settings;
        settings.maxDepth = depth;
        const MeasuredRender measured = measureAgainst(loaded, settings, options.repeats(), reference);
        const RayCounters& rays = measured.result.rays;
        std::vector<std::string> row = {std::to_string(depth)};
        append(row, measurementCells(measured.render, 1.0, 4));
        append(row, {formatNumber(static_cast<double>(rays.total()) / (static_cast<double>(side) * side), 3)});
        append(row, errorCells(measured.rmse, 6));
        table.rows.push_back(row);
    }
    table.notes = {"scene " + options.scene + " (mirror, steel, glazes and glass) at " + std::to_string(side) + " x " +
                       std::to_string(side) + " pixels with its spp and sampling; error against max_depth " +
                       std::to_string(referenceDepth) + " over every channel clamped to [0, 1]",
                   timingNote(options)};
    return table;
}

// ------------------------------------------------------------------------------------------------
// 5. Builder, 6. intersector

BenchTable builderTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "builder";
    table.title = "Tree builder: midpoint (the report's) against SAH";
    table.columns = {"builder"};
    append(table.columns, measurementColumns("build ms"));
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"sah cost", "nodes per ray", "triangles per ray", "pixels differing from sah"});
    const int threads = threadCount(options);
    const int side = options.imageSide();
    std::map<AABBoxTree::Builder, RenderResult> renders;
    std::vector<std::vector<std::string>> rows;
    for (const AABBoxTree::Builder builder : {AABBoxTree::Builder::midpoint, AABBoxTree::Builder::sah}) {
        LoadOptions load;
        load.builder = builder;
        const Measurement build = measureSceneBuilds(options.scene, options.repeats(), load);
        const LoadedScene loaded = loadForBench(options.scene, load, threads, side);
        const Measurement render = timeRenders(loaded, loaded.settings, options.repeats(), &renders[builder]);
        const FlatTriangles flat = FlatTriangles::fromScene(loaded.description.scene, treeOf(loaded, load));
        const TraversalCounts visits = visitsPerPrimaryRay(flat, loaded, options.quick ? 10000 : 40000, threads);
        std::vector<std::string> row = {builderName(builder)};
        append(row, measurementCells(build, 1e3, 1));
        append(row, measurementCells(render, 1.0, 3));
        append(row, {formatNumber(flat.tree().sahCost(), 2), formatNumber(visits.nodesPerRay(), 1),
                     formatNumber(visits.trianglesPerRay(), 1)});
        rows.push_back(row);
    }
    const std::size_t differing =
        countDifferentPixels(renders[AABBoxTree::Builder::midpoint].image, renders[AABBoxTree::Builder::sah].image);
    rows[0].push_back(std::to_string(differing));
    rows[1].push_back("0");
    table.rows = rows;
    table.notes = {"scene " + options.scene + ", " + std::to_string(side) + " x " + std::to_string(side) +
                       " pixels with its spp, sampling and effects, the scene's leaf size",
                   timingNote(options) + "; build: all the scene's trees",
                   std::string("images ") + (differing == 0 ? "identical" : "not identical") +
                       ": pixels differing = an exact float comparison of the two renders. A tree changes only the "
                       "order in which triangles are tested; pixels can differ only where two hits tie in t "
                       "(a ray through a shared edge), which shade alike up to interpolation",
                   "sah cost and visits per ray: one tree over all the scene's triangles (see the leaf-size table)"};
    return table;
}

BenchTable intersectorTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "intersector";
    table.title = "What robustness costs: Moller-Trumbore against watertight, plain box test against robust";
    table.columns = {"triangle test", "box test", "code"};
    append(table.columns, measurementColumns("primary mrays/s"));
    append(table.columns, {"leaked rays", "probe rays"});
    const int threads = threadCount(options);
    const int repeats = options.repeats();

    // The closed-mesh case: the probe rays of every closed mesh, and the meshes' trees built once.
    const int raysPerMesh = options.quick ? 10000 : 100000;
    struct Probe {
        std::vector<Ray> rays;
        std::unique_ptr<TriangleSoup> watertight, mollerTrumbore;
        std::unique_ptr<FlatTriangles> flat;
    };
    std::vector<Probe> probes;
    std::uint64_t seed = 1;
    for (ClosedMeshCase& c : closedMeshCases()) {
        Probe probe;
        probe.rays = closedMeshProbeRays(c.mesh, c.interior, raysPerMesh, seed++);
        probe.flat = std::make_unique<FlatTriangles>(FlatTriangles::fromMesh(c.mesh, TreeSettings{}));
        probe.watertight = std::make_unique<TriangleSoup>(c.mesh, TreeSettings{}, false, TriangleTest::watertight);
        probe.mollerTrumbore = std::make_unique<TriangleSoup>(std::move(c.mesh), TreeSettings{}, false,
                                                              TriangleTest::mollerTrumbore);
        probes.push_back(std::move(probe));
    }
    std::uint64_t probeRays = 0;
    for (const Probe& probe : probes) {
        probeRays += probe.rays.size();
    }
    const auto countLeaks = [&](const std::function<bool(const Probe&, const Ray&)>& hits) {
        std::uint64_t leaks = 0;
        for (const Probe& probe : probes) {
            const auto count = static_cast<long long>(probe.rays.size());
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) reduction(+ : leaks)
            for (long long i = 0; i < count; ++i) {
                leaks += hits(probe, probe.rays[static_cast<std::size_t>(i)]) ? 0 : 1;
            }
        }
        return leaks;
    };
    constexpr float infinity = std::numeric_limits<float>::infinity();

    // The renderer's code: `bench rays` on the scene with each triangle test.
    for (const TriangleTest test : {TriangleTest::watertight, TriangleTest::mollerTrumbore}) {
        LoadOptions load;
        load.triangleTest = test;
        const RayBenchmark rays = benchmarkRays(options.scene, threads, repeats, load);
        const std::uint64_t leaks = countLeaks([&](const Probe& probe, const Ray& ray) {
            SurfaceHit hit;
            const TriangleSoup& soup = test == TriangleTest::watertight ? *probe.watertight : *probe.mollerTrumbore;
            return soup.intersect(ray, infinity, hit);
        });
        std::vector<std::string> row = {triangleTestName(test), "robust", "renderer"};
        append(row, {formatNumber(rays.primaryMraysPerSecond.median, 3), formatNumber(rays.primaryMraysPerSecond.min, 3),
                     formatNumber(rays.primaryMraysPerSecond.max, 3)});
        append(row, {integerText(leaks), integerText(probeRays)});
        table.rows.push_back(row);
    }

    // The bench's own walk over one tree of the scene's triangles, with each box and triangle test.
    const LoadedScene loaded = loadForBench(options.scene, {}, threads, 0);
    const FlatTriangles flat = FlatTriangles::fromScene(loaded.description.scene, loaded.description.tree);
    const Camera camera(loaded.description.camera, loaded.settings.width, loaded.settings.height);
    const auto pixels = samplePixels(loaded.settings.width, loaded.settings.height,
                                     options.quick ? 100000 : std::numeric_limits<std::size_t>::max());
    struct Variant {
        BoxTest box;
        TriangleTest test;
    };
    const std::vector<Variant> variants = {{BoxTest::robust, TriangleTest::watertight},
                                           {BoxTest::robust, TriangleTest::mollerTrumbore},
                                           {BoxTest::plain, TriangleTest::watertight},
                                           {BoxTest::plain, TriangleTest::mollerTrumbore}};
    const auto count = static_cast<long long>(pixels.size());
    const auto trace = [&](const Variant& variant) {
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
        for (long long i = 0; i < count; ++i) {
            const auto [x, y] = pixels[static_cast<std::size_t>(i)];
            float t = 0.0f;
            flat.closestHit(camera.generateRay(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f), infinity,
                            t, variant.box, variant.test);
        }
    };
    // One warm-up pass of each, then the timed passes taking turns, so that a drift of the machine's
    // speed touches the four alike.
    std::vector<std::vector<double>> seconds(variants.size());
    for (const Variant& variant : variants) {
        trace(variant);
    }
    for (int r = 0; r < repeats; ++r) {
        for (std::size_t v = 0; v < variants.size(); ++v) {
            const auto begin = std::chrono::steady_clock::now();
            trace(variants[v]);
            seconds[v].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
        }
    }
    for (std::size_t v = 0; v < variants.size(); ++v) {
        const Variant& variant = variants[v];
        const Measurement time = Measurement::of(seconds[v]);
        const double rays = static_cast<double>(pixels.size()) * 1e-6;
        const std::uint64_t leaks = countLeaks([&](const Probe& probe, const Ray& ray) {
            float t = 0.0f;
            return probe.flat->closestHit(ray, infinity, t, variant.box, variant.test);
        });
        std::vector<std::string> row = {triangleTestName(variant.test), boxTestName(variant.box), "bench walk"};
        append(row, {formatNumber(rays / time.median, 3), formatNumber(rays / time.max, 3),
                     formatNumber(rays / time.min, 3)});
        append(row, {integerText(leaks), integerText(probeRays)});
        table.rows.push_back(row);
    }
    table.notes = {
        "primary mrays/s: pixel-center primary rays (closest hit) of " + options.scene + " at its own resolution. "
            "renderer: `tessera bench rays` with --intersector (the renderer's tree per mesh and top-level tree); "
            "bench walk: the bench's own traversal of one tree over all the scene's triangles, where only the box "
            "and triangle tests change, so its rows compare with each other and not with the renderer's",
        "robust box: NaN-safe slab test with the exit distance enlarged by 1 + 2 gamma(3) (pbrt-v4); plain: the "
        "same without the enlargement. The bench walk's four variants are timed in turns after a warm-up pass of "
        "each",
        "leaked rays: of " + std::to_string(probeRays) + " rays from inside closed meshes (icospheres of levels 0 "
            "to 7, a box, a perturbed icosphere; 30 % aimed exactly at vertices, 40 % at edges, 30 % random, some "
            "with zero direction components), those that hit nothing. A closed mesh must stop every one",
        timingNote(options)};
    return table;
}

// ------------------------------------------------------------------------------------------------
// 7. Rays, 8. effects

BenchTable raysTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "rays";
    table.title = "Rays through the tree: primary and shadow";
    table.columns = {"scene", "triangles", "rays"};
    append(table.columns, measurementColumns("build ms"));
    append(table.columns, measurementColumns("primary mrays/s"));
    append(table.columns, measurementColumns("shadow mrays/s"));
    for (const std::string& scene : {options.icosphereScene, options.scene}) {
        const RayBenchmark r = benchmarkRays(scene, threadCount(options), options.repeats(), {});
        std::vector<std::string> row = {scene, integerText(r.triangles), integerText(r.primaryRays)};
        append(row, measurementCells(r.buildSeconds, 1e3, 1));
        append(row, measurementCells(r.primaryMraysPerSecond, 1.0, 3));
        append(row, measurementCells(r.shadowMraysPerSecond, 1.0, 3));
        table.rows.push_back(row);
    }
    table.notes = {"`tessera bench rays`: one pixel-center primary ray per pixel at the scene's resolution (closest "
                   "hit), then one shadow ray per hit toward the first light (any hit); mrays/s over " +
                       std::to_string(options.repeats()) + " repeats after a warm-up pass, " +
                       std::to_string(threadCount(options)) + " threads"};
    return table;
}

BenchTable effectsTable(const BenchOptions& options) {
    BenchTable table;
    table.name = "effects";
    table.title = "Effects: what each effect the scene needs costs";
    table.columns = {"variant"};
    append(table.columns, measurementColumns("render s"));
    append(table.columns, {"primary rays", "shadow rays", "reflection rays", "refraction rays",
                           "pixels differing from all"});
    EffectsBenchOptions effects;
    effects.threads = options.threads;
    effects.repeats = options.repeats();
    effects.width = options.quick ? 160 : 400;
    effects.height = effects.width;
    const EffectsBenchmark result = benchmarkEffects(options.scene, effects);
    for (const EffectsVariant& variant : result.variants) {
        std::vector<std::string> row = {variant.name};
        append(row, measurementCells(variant.renderSeconds, 1.0, 3));
        append(row, {integerText(variant.rays.primary), integerText(variant.rays.shadow),
                     integerText(variant.rays.reflection), integerText(variant.rays.refraction),
                     integerText(variant.pixelsDifferingFromAll)});
        table.rows.push_back(row);
    }
    table.notes = {"`tessera bench effects` on " + options.scene + " at " + std::to_string(result.width) + " x " +
                       std::to_string(result.height) + ", " + std::to_string(result.spp) +
                       " spp: auto = the effects the scene needs, all = every effect's work at every hit, -name = "
                       "auto with that effect off",
                   "each time: median (min, max) of " + std::to_string(result.repeats) +
                       " renders after a warm-up render, variants interleaved"};
    return table;
}

#ifdef TESSERA_HAVE_EMBREE
// `tessera bench embree` on the rays table's scenes, for `bench all` when Embree is built in: one
// row a figure and one column a scene (the comparison has some thirty figures), each throughput as
// its median with min-max, every ratio of tessera's to the Embree query that returns the same.
BenchTable embreeTable(const BenchOptions& options) {
    const std::vector<std::string> scenes = {options.icosphereScene, options.scene};
    std::vector<EmbreeComparison> runs;
    for (const std::string& scene : scenes) {
        runs.push_back(compareWithEmbree(scene, threadCount(options), options.repeats(), {}));
    }
    BenchTable table;
    table.name = "embree";
    table.title = "Against Intel Embree: the same primary and shadow rays";
    table.columns = {"figure"};
    append(table.columns, scenes);
    const auto row = [&](const std::string& figure, const auto& cell) {
        std::vector<std::string> cells = {figure};
        for (const EmbreeComparison& c : runs) {
            cells.push_back(cell(c));
        }
        table.rows.push_back(cells);
    };
    using Figure = Measurement EmbreeComparison::*;
    const auto measured = [&](const std::string& figure, Figure m, double scale, int decimals) {
        row(figure, [&](const EmbreeComparison& c) {
            const Measurement& v = c.*m;
            return formatNumber(v.median * scale, decimals) + " (" + formatNumber(v.min * scale, decimals) + "-" +
                   formatNumber(v.max * scale, decimals) + ")";
        });
    };
    const auto ratio = [&](const std::string& figure, Figure a, Figure b) {
        row(figure, [&](const EmbreeComparison& c) {
            return formatNumber((c.*b).median > 0.0 ? (c.*a).median / (c.*b).median : 0.0, 2);
        });
    };
    const auto count = [&](const std::string& figure, std::size_t EmbreeComparison::*n) {
        row(figure, [&](const EmbreeComparison& c) { return integerText(c.*n); });
    };
    using C = EmbreeComparison;
    count("triangles", &C::triangles);
    row("tessera's ray kernel", [](const C& c) { return c.isa; });
    measured("build ms: tessera", &C::tesseraBuildSeconds, 1e3, 1);
    measured("build ms: Embree", &C::embreeBuildSeconds, 1e3, 1);
    ratio("build: tessera / Embree", &C::tesseraBuildSeconds, &C::embreeBuildSeconds);
    measured("single rays Mrays/s: tessera found", &C::foundMraysPerSecond, 1.0, 2);
    measured("single rays Mrays/s: tessera found + described", &C::tesseraMraysPerSecond, 1.0, 2);
    measured("single rays Mrays/s: Embree rtcIntersect1", &C::embreeMraysPerSecond, 1.0, 2);
    measured("single rays Mrays/s: Embree rtcIntersect1, robust", &C::embreeRobustMraysPerSecond, 1.0, 2);
    ratio("single rays: found / robust rtcIntersect1", &C::foundMraysPerSecond, &C::embreeRobustMraysPerSecond);
    ratio("single rays: found + described / robust rtcIntersect1", &C::tesseraMraysPerSecond,
          &C::embreeRobustMraysPerSecond);
    measured("packets Mrays/s: tessera 4 x 4 found", &C::foundPacket16MraysPerSecond, 1.0, 2);
    measured("packets Mrays/s: tessera 4 x 4 found + described", &C::tesseraPacket16MraysPerSecond, 1.0, 2);
    measured("packets Mrays/s: tessera 8 x 8 found", &C::foundPacket64MraysPerSecond, 1.0, 2);
    measured("packets Mrays/s: tessera 8 x 8 found + described", &C::tesseraPacket64MraysPerSecond, 1.0, 2);
    measured("packets Mrays/s: Embree rtcIntersect16 (4 x 4)", &C::embreePacketMraysPerSecond, 1.0, 2);
    ratio("packets: 4 x 4 found / rtcIntersect16", &C::foundPacket16MraysPerSecond, &C::embreePacketMraysPerSecond);
    ratio("packets: 8 x 8 found / rtcIntersect16", &C::foundPacket64MraysPerSecond, &C::embreePacketMraysPerSecond);
    ratio("packets: 8 x 8 found + described / rtcIntersect16", &C::tesseraPacket64MraysPerSecond,
          &C::embreePacketMraysPerSecond);
    measured("shadow rays Mrays/s: tessera single", &C::tesseraShadowMraysPerSecond, 1.0, 2);
    measured("shadow rays Mrays/s: tessera 4 x 4", &C::tesseraShadowPacket16MraysPerSecond, 1.0, 2);
    measured("shadow rays Mrays/s: tessera 8 x 8", &C::tesseraShadowPacket64MraysPerSecond, 1.0, 2);
    measured("shadow rays Mrays/s: Embree rtcOccluded1", &C::embreeShadowMraysPerSecond, 1.0, 2);
    measured("shadow rays Mrays/s: Embree rtcOccluded16 (4 x 4)", &C::embreeShadowPacketMraysPerSecond, 1.0, 2);
    ratio("shadow rays: single / rtcOccluded1", &C::tesseraShadowMraysPerSecond, &C::embreeShadowMraysPerSecond);
    ratio("shadow rays: 8 x 8 / rtcOccluded16", &C::tesseraShadowPacket64MraysPerSecond,
          &C::embreeShadowPacketMraysPerSecond);
    count("pixels whose hit differs from Embree's", &C::differingPixels);
    count("shadow rays whose answer differs from Embree's", &C::differingShadows);
    count("rays whose packet hit is not their single-ray hit", &C::packetMismatches);
    count("records whose t is not their described hit's", &C::recordMismatches);
    table.notes = {"`tessera bench embree SCENE` with Embree " + runs.front().embreeVersion +
                       ": pixel-center primary rays at each scene's resolution, traced by tessera and by "
                       "Embree over the same world-space triangles (rtcIntersect1, the same on a "
                       "RTC_SCENE_FLAG_ROBUST scene, rtcIntersect16 on 4 x 4 pixel packets), then one shadow ray "
                       "per hit toward the first light (tessera's any-hit path, rtcOccluded1, rtcOccluded16); "
                       "tessera's rays found (Scene::closestHit: t, object, triangle, barycentrics, what Embree's "
                       "queries return: the figure to compare) and found + described (Scene::intersect: the "
                       "whole SurfaceHit a renderer shades); each figure median (min-max); a hit differs when it "
                       "is a hit against a miss or its t is apart by more than 1e-4 relative",
                   timingNote(options)};
    return table;
}
#endif

// ------------------------------------------------------------------------------------------------
// bench all

struct Plot {
    std::string name;    // file stem
    std::string script;  // gnuplot commands after the terminal and output lines
};

// The adaptive table's plot command: for each scene its uniform rows, then its adaptive rows.
std::string adaptivePlotLines(const std::string& csvFile) {
    const int uniformRows = static_cast<int>(uniformSppSteps().size());
    const int adaptiveRows = static_cast<int>(adaptiveThresholds().size());
    std::string lines;
    int row = 0;
    for (const char* scene : {"default", "cornell", "textured", "kitchen"}) {
        for (const bool adaptive : {false, true}) {
            const int rows = adaptive ? adaptiveRows : uniformRows;
            lines += (row == 0 ? "plot " + csvFile : std::string(", \\\n     ''")) + " every ::" + std::to_string(row) +
                     "::" + std::to_string(row + rows - 1) + " using 4:8 with linespoints title '" + scene +
                     (adaptive ? " adaptive'" : " uniform'");
            row += rows;
        }
    }
    return lines + "\n";
}

// gnuplot scripts over the CSVs in `folder` (columns by position, as the tables above write them).
std::vector<Plot> plotsFor(const std::string& folder) {
    const auto csv = [&](const std::string& stem) { return "'" + folder + "/" + stem + ".csv'"; };
    return {
        {"leaf-size",
         "set title 'Leaf size against build and render time (the report''s Figure 3)'\n"
         "set xlabel 'most triangles per leaf'\nset logscale x 2\n"
         "set ylabel 'render time (s)'\nset y2label 'build time (ms)'\nset ytics nomirror\nset y2tics\n"
         "set key top center\n"
         "plot " + csv("leaf-size") + " every ::0::7 using 1:5:6:7 with yerrorlines title 'render (s)', \\\n"
         "     '' every ::0::7 using 1:2:3:4 axes x1y2 with yerrorlines title 'build (ms)'\n"},
        {"tile-size",
         "set title 'Tile size against render time (the report''s Table 2)'\n"
         "set xlabel 'tile side (pixels)'\nset logscale x 2\nset ylabel 'render time (s)'\nset key off\n"
         "plot " + csv("tile-size") + " using 1:3:4:5 with yerrorlines\n"},
        {"spp-error",
         "set title 'Error against time by sampling strategy (spp 1 to 64)'\n"
         "set xlabel 'render time (s)'\nset ylabel 'RMSE against 1024-spp jittered'\nset logscale xy\n"
         "plot " + csv("spp") + " every ::0::5 using 3:6 with linespoints title 'jittered', \\\n"
         "     '' every ::6::11 using 3:6 with linespoints title 'regular', \\\n"
         "     '' every ::12::17 using 3:6 with linespoints title 'random'\n"},
        {"light-samples-error",
         "set title 'Error against time by light samples per shading point (1 to 256)'\n"
         "set xlabel 'render time (s)'\nset ylabel 'RMSE against 1024 light samples'\nset logscale xy\nset key off\n"
         "plot " + csv("light-samples") + " using 2:6 with linespoints, '' using 2:6:1 with labels offset 1,0.5 notitle\n"},
        {"adaptive-error",
         "set title 'Error against time: uniform jittered 1 to 64 spp and adaptive " +
             std::to_string(AdaptiveSampling{}.minSpp) + " to " + std::to_string(adaptiveMaxSpp) + " spp'\n"
         "set xlabel 'render time (s)'\nset ylabel 'RMSE against 1024-spp jittered'\nset logscale xy\n"
         "set key outside right\n" + adaptivePlotLines(csv("adaptive"))},
        {"texture-filter-error",
         "set title 'Error against time: bilinear and trilinear lookups at 1, 4 and 16 spp'\n"
         "set xlabel 'render time (s)'\nset ylabel 'RMSE against 1024-spp bilinear'\nset logscale xy\n"
         "set key outside right\n"
         "plot " + csv("texture-filter") + " every ::0::2 using 4:7 with linespoints title 'receding plane bilinear', \\\n"
         "     '' every ::3::5 using 4:7 with linespoints title 'receding plane trilinear', \\\n"
         "     '' every ::6::8 using 4:7 with linespoints title 'textured bilinear', \\\n"
         "     '' every ::9::11 using 4:7 with linespoints title 'textured trilinear'\n"},
        {"depth-error",
         "set title 'Error against time by max depth (0 to 16; reference: 32)'\n"
         "set xlabel 'render time (s)'\nset ylabel 'RMSE against max depth 32'\nset logscale xy\nset key off\n"
         "plot " + csv("depth") + " using 2:6 with linespoints, '' using 2:6:1 with labels offset 1,0.5 notitle\n"},
        {"threads",
         "set title 'Speed-up against threads'\nset xlabel 'threads'\nset ylabel 'speed-up'\nset key left\n"
         "plot " + csv("threads") + " using 1:5 with linespoints title 'measured', x title 'linear'\n"},
    };
}

std::string machineText(const BenchOptions& options, const std::string& command) {
    std::string text;
    text += "| | |\n|---|---|\n";
    text += "| CPU | " + cpuModel() + " |\n";
    text += "| ray kernel | " + std::string(isaName(bestIsa())) + " (chosen at start-up) |\n";
    text += "| cores | " + std::to_string(omp_get_num_procs()) + " logical |\n";
    text += "| threads | " + std::to_string(threadCount(options)) + " |\n";
#if defined(__clang__)
    text += std::string("| compiler | clang ") + __clang_version__ + " |\n";
#elif defined(__GNUC__)
    text += std::string("| compiler | g++ ") + __VERSION__ + " |\n";
#endif
    text += std::string("| flags | `") + TESSERA_CXX_FLAGS + "` |\n";
    text += std::string("| build type | ") + TESSERA_BUILD_TYPE + " |\n";
    text += "| mode | " + std::string(options.quick ? "quick (3 repeats, small images)" : "full") + " |\n";
    text += "| command | `" + command + "` |\n";
    return text;
}

void writeText(const std::string& text, const std::string& path) {
    writeFileAtomically(text.data(), text.size(), path);
}

}  // namespace

BenchTable runBenchTable(const std::string& name, const BenchOptions& options) {
    if (name == "leaf-size") return leafSizeTable(options);
    if (name == "tile-size") return tileSizeTable(options);
    if (name == "threads") return threadsTable(options);
    if (name == "spp") return sppTable(options);
    if (name == "light-samples") return lightSamplesTable(options);
    if (name == "adaptive") return adaptiveTable(options);
    if (name == "depth") return depthTable(options);
    if (name == "builder") return builderTable(options);
    if (name == "intersector") return intersectorTable(options);
    if (name == "rays") return raysTable(options);
    if (name == "effects") return effectsTable(options);
    if (name == "texture-filter") return textureFilterTable(options);
    throw Error(ExitCode::usage, "unknown bench table '" + name + "'");
}

void runAllBenchTables(const BenchOptions& options, const std::string& folder, const std::string& command) {
    namespace fs = std::filesystem;
    std::error_code error;
    fs::create_directories(folder, error);
    if (error) {
        throw Error(ExitCode::usage, folder + ": cannot create the folder: " + error.message());
    }
    const auto start = std::chrono::steady_clock::now();
    std::string tables;
    std::vector<std::string> names = benchTableNames();
#ifdef TESSERA_HAVE_EMBREE
    names.push_back("embree");
#endif
    for (const std::string& name : names) {
        const auto tableStart = std::chrono::steady_clock::now();
        std::fprintf(stderr, "tessera: bench %s ...\n", name.c_str());
#ifdef TESSERA_HAVE_EMBREE
        const BenchTable table = name == "embree" ? embreeTable(options) : runBenchTable(name, options);
#else
        const BenchTable table = runBenchTable(name, options);
#endif
        writeText(table.toCsv(), folder + "/" + name + ".csv");
        tables += table.toMarkdown() + "\nCSV: [" + name + ".csv](" + name + ".csv)\n\n";
        std::fprintf(stderr, "tessera: bench %s: %.1f s\n", name.c_str(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - tableStart).count());
    }
    std::string plots = "## Plots\n\n";
    for (const Plot& plot : plotsFor(folder)) {
        const std::string scriptPath = folder + "/" + plot.name + ".gp";
        writeText("set terminal pngcairo size 900,600\nset output '" + folder + "/" + plot.name + ".png'\n" +
                      "set datafile separator ','\nset key autotitle columnhead\nset grid\n" + plot.script,
                  scriptPath);
        const std::string run = "gnuplot '" + scriptPath + "'";
        if (std::system(run.c_str()) == 0) {
            plots += "![" + plot.name + "](" + plot.name + ".png)\n\n";
        } else {
            std::fprintf(stderr, "tessera: warning: gnuplot failed on %s; the plot is missing\n", scriptPath.c_str());
            plots += "- " + plot.name + ".png: not made (gnuplot failed on " + plot.name + ".gp)\n\n";
        }
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string text = "# tessera benchmark results\n\nWritten by `make bench` (`tessera bench all`); every "
                       "figure below was measured by that run. Rerun it to refresh them.\n\n" +
                       machineText(options, command) + "| total time | " + formatNumber(total, 0) + " s |\n\n" +
                       tables + plots;
    writeText(text, folder + "/results.md");
}

}  // namespace tessera
