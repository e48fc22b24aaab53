#include "tessera/bench/LoadBench.hpp"

#include "tessera/bench/Bench.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/SceneLoader.hpp"

#include <tiny_obj_loader.h>

#include <unistd.h>

#include <omp.h>

#include <chrono>
#include <filesystem>
#include <functional>

namespace tessera {

namespace fs = std::filesystem;

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// `repeats` timed runs after a warm-up, each after `prepare` (untimed).
Measurement timePrepared(int repeats, const std::function<void()>& prepare, const std::function<void()>& run) {
    std::vector<double> seconds;
    for (int i = 0; i <= repeats; ++i) {
        prepare();
        const double start = now();
        run();
        if (i > 0) {
            seconds.push_back(now() - start);
        }
    }
    return Measurement::of(seconds);
}

// A temporary folder of its own, removed with everything in it when it goes.
class TemporaryFolder {
public:
    TemporaryFolder() : path_(fs::temp_directory_path() / ("tessera-bench-load-" + std::to_string(::getpid()))) {
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TemporaryFolder() {
        std::error_code ignored;
        fs::remove_all(path_, ignored);
    }
    TemporaryFolder(const TemporaryFolder&) = delete;
    TemporaryFolder& operator=(const TemporaryFolder&) = delete;
    const fs::path& path() const { return path_; }

    void empty() const {
        for (const auto& entry : fs::directory_iterator(path_)) {
            fs::remove_all(entry.path());
        }
    }

private:
    fs::path path_;
};

std::string cell(double seconds) {
    return formatNumber(seconds * 1e3, 1);
}

}  // namespace

BenchTable loadTable(const std::string& objPath, int repeats, int threads, bool cache) {
    if (threads > 0) {
        omp_set_num_threads(threads);
    }
    const std::uint64_t fileBytes = readInputFile(objPath, objFileInput).size();  // fails as a load would
    const std::string folder = fs::path(objPath).parent_path().string();
    const std::string mtlFolder = folder.empty() ? "" : folder + "/";

    // tinyobjloader alone, as loadObj calls it.
    const Measurement tinyobj = timeRuns(repeats, [&] {
        tinyobj::attrib_t attrib;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> materials;
        std::string warning;
        std::string error;
        if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warning, &error, objPath.c_str(), mtlFolder.c_str(),
                              /*triangulate=*/false, /*default_vcols_fallback=*/false)) {
            throw Error(ExitCode::badInput, objPath + ": tinyobjloader cannot parse it: " + error);
        }
    });

    // tessera's load up to the mesh the builder takes.
    Mesh mesh;
    const Measurement load = timeRuns(repeats, [&] {
        Scene scene;
        Warnings warnings;
        const int fallback = scene.addMaterial(Material{});
        mesh = loadObj(objPath, ObjOptions{}, fallback, scene, warnings);
    });
    const Measurement build = timePrepared(
        repeats, [] {}, [&] { const TriangleSoup soup(mesh, TreeSettings{}); });

    LoadOptions noCache;
    const Measurement whole = timeRuns(repeats, [&] { loadSceneFile(objPath, noCache); });

    BenchTable table;
    table.name = "load";
    table.title = "Loading " + fs::path(objPath).filename().string();
    table.columns = {"step", "ms", "ms min", "ms max", "x tinyobjloader"};
    const auto row = [&](const std::string& step, const Measurement& m) {
        table.rows.push_back({step, cell(m.median), cell(m.min), cell(m.max), formatNumber(m.median / tinyobj.median, 2)});
    };
    row("tinyobjloader LoadObj alone (no triangulation, MTL files read)", tinyobj);
    row("tessera loadObj: read, checked, parsed, polygons split, vertices shared (the builder's input)", load);
    row("tree build of that mesh (binned SAH, wide tree, blocks)", build);
    row("tessera render MESH.obj's whole load, no cache (--no-cache)", whole);
    if (cache) {
        const TemporaryFolder cacheFolder;
        LoadOptions cached;
        cached.meshCacheFolder = cacheFolder.path().string();
        const Measurement writing =
            timePrepared(repeats, [&] { cacheFolder.empty(); }, [&] { loadSceneFile(objPath, cached); });
        const Measurement reading = timeRuns(repeats, [&] { loadSceneFile(objPath, cached); });
        std::uintmax_t entryBytes = 0;
        for (const auto& entry : fs::directory_iterator(cacheFolder.path())) {
            entryBytes += entry.file_size();
        }
        row("the same, first load: parsed, built and written to the mesh cache", writing);
        row("the same, second load: read from the mesh cache", reading);
        table.notes.push_back("mesh cache entry: " + formatNumber(static_cast<double>(entryBytes) / (1024.0 * 1024.0), 1) +
                              " MiB, in a temporary cache folder");
    }
    table.notes.push_back(objPath + ": " + std::to_string(fileBytes) + " bytes, " + std::to_string(mesh.triangles.size()) +
                          " triangles, " + std::to_string(mesh.vertexCount()) + " vertices");
    table.notes.push_back("each time: median (min, max) of " + std::to_string(repeats) + " runs after one warm-up run; " +
                          cpuModel() + ", " + std::to_string(omp_get_max_threads()) +
                          " threads for the tree builds (the OBJ is read on one)");
    return table;
}

}  // namespace tessera
