#include "tessera/scene/SceneBuilder.hpp"

#include "tessera/geometry/TriangleSoup.hpp"

#include <chrono>

namespace tessera {

double buildScene(std::vector<ObjectRecord>& records, const TreeSettings& tree, TriangleTest test, Scene& scene) {
    double seconds = 0.0;
    const auto timed = [&seconds](auto&& build) {
        const auto start = std::chrono::steady_clock::now();
        build();
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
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
            std::unique_ptr<TriangleSoup> soup;
            timed([&] { soup = std::make_unique<TriangleSoup>(std::move(record.mesh), tree, record.cullBackfaces, test); });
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
