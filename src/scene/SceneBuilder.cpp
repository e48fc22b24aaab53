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
    for (ObjectRecord& record : records) {
        std::unique_ptr<Object> object = std::move(record.shape);
        if (!object) {
            std::unique_ptr<TriangleSoup> soup;
            timed([&] { soup = std::make_unique<TriangleSoup>(std::move(record.mesh), tree, record.cullBackfaces, test); });
            if (record.built) {
                record.built(*soup);
            }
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
