#include "tessera/scene/SceneBuilder.hpp"

#include "tessera/geometry/TriangleSoup.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>

namespace tessera {

namespace {

// Meshes of at most this many triangles keep the threads poorly busy: their top nodes bin and
// partition on one thread (AABBoxTree's threshold for doing those in chunks), and only subtrees
// above 8,192 triangles are tasks. Such meshes are built side by side, one per thread.
constexpr std::size_t smallMesh = 131072;

}  // namespace

double buildScene(std::vector<ObjectRecord>& records, const TreeSettings& tree, TriangleTest test, Scene& scene) {
    double seconds = 0.0;
    const auto timed = [&seconds](auto&& build) {
        const auto start = std::chrono::steady_clock::now();
        build();
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    // The small meshes' own builds first, side by side (a soup is the same whichever thread builds
    // it, so the scene is too); their errors wait for their turn below, so that the first error
    // by record order is the one thrown, as when every mesh was built in turn.
    std::vector<std::unique_ptr<TriangleSoup>> builtSmall(records.size());
    std::vector<std::exception_ptr> errors(records.size());
    std::vector<std::size_t> small;
    for (std::size_t i = 0; i < records.size(); ++i) {
        if (!records[i].shape && !records[i].meshOf && records[i].mesh.triangles.size() <= smallMesh) {
            small.push_back(i);
        }
    }
    // Largest first, so that the last to start are short.
    std::stable_sort(small.begin(), small.end(), [&records](std::size_t a, std::size_t b) {
        return records[a].mesh.triangles.size() > records[b].mesh.triangles.size();
    });
    timed([&] {
        const auto count = static_cast<std::int64_t>(small.size());
#pragma omp parallel for schedule(dynamic) if (count > 1)
        for (std::int64_t k = 0; k < count; ++k) {
            ObjectRecord& record = records[small[static_cast<std::size_t>(k)]];
            try {
                builtSmall[small[static_cast<std::size_t>(k)]] =
                    std::make_unique<TriangleSoup>(std::move(record.mesh), tree, record.cullBackfaces, test);
            } catch (...) {
                errors[small[static_cast<std::size_t>(k)]] = std::current_exception();
            }
        }
    });
    std::vector<const TriangleSoup*> soups(records.size(), nullptr);  // each mesh record's, once made
    for (std::size_t i = 0; i < records.size(); ++i) {
        ObjectRecord& record = records[i];
        std::unique_ptr<Object> object = std::move(record.shape);
        if (object) {
            soups[i] = dynamic_cast<const TriangleSoup*>(object.get());  // a mesh the cache made, or null
        } else if (record.meshOf) {
            // Contract: meshOf names an earlier mesh record (the readers record it so). The copy
            // shares that soup's arrays and keeps its placement; this object's own is set below.
            auto copy = std::make_unique<TriangleSoup>(*soups[*record.meshOf]);
            copy->setTransform(Transform{});
            object = std::move(copy);
        } else {
            if (errors[i]) {
                std::rethrow_exception(errors[i]);
            }
            std::unique_ptr<TriangleSoup> soup = std::move(builtSmall[i]);
            if (!soup) {
                timed([&] { soup = std::make_unique<TriangleSoup>(std::move(record.mesh), tree, record.cullBackfaces, test); });
            }
            if (record.built) {
                record.built(*soup);
            }
            soups[i] = soup.get();
            object = std::move(soup);
        }
        if (record.material) {
            object->setMaterialIndex(*record.material);
        }
        if (record.transform) {
            object->setTransform(*record.transform);
        }
        scene.addObject(std::move(object));
    }
    timed([&] { scene.build(); });
    return seconds;
}

}  // namespace tessera
