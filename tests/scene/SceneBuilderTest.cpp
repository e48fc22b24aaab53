// buildScene builds meshes of up to 131,072 triangles side by side on the OpenMP threads: the scene
// it makes, object by object and tree by tree, must not depend on how many threads there are.

#include "tessera/appearance/Material.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/scene/SceneBuilder.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

using namespace tessera;

namespace {

// Meshes of very different sizes (so that the threads finish them in another order than they
// start them) and a copy of one of them.
std::vector<ObjectRecord> records() {
    std::vector<ObjectRecord> out;
    const auto add = [&out](Mesh mesh) {
        ObjectRecord record;
        record.mesh = std::move(mesh);
        out.push_back(std::move(record));
    };
    add(makeCube(glm::vec3(0.0f), glm::vec3(1.0f), 0));
    add(makeIcosphere(5, glm::vec3(2.0f, 0.0f, 0.0f), 1.0f, true, 0));
    add(makeGrid(glm::vec3(0.0f, -1.0f, 0.0f), 8.0f, 6.0f, 90, 70, 0));
    add(makeIcosphere(2, glm::vec3(-2.0f, 0.0f, 0.0f), 0.5f, false, 0));
    ObjectRecord copy;
    copy.meshOf = 1;
    out.push_back(std::move(copy));
    return out;
}

std::unique_ptr<Scene> buildWith(int threads) {
    const int previous = omp_get_max_threads();
    omp_set_num_threads(threads);
    std::vector<ObjectRecord> objects = records();
    auto scene = std::make_unique<Scene>();
    scene->addMaterial(Material{});  // the meshes' material 0
    buildScene(objects, TreeSettings{}, TriangleTest::watertight, *scene);
    omp_set_num_threads(previous);
    return scene;
}

template <int W>
::testing::AssertionResult sameBlocks(const BlockedTriangles<W>& a, const BlockedTriangles<W>& b) {
    // An empty array's data() may be null, which memcmp must not be given (UBSan).
    if (a.tree.nodes().size() != b.tree.nodes().size() ||
        (!a.tree.nodes().empty() &&
         std::memcmp(a.tree.nodes().data(), b.tree.nodes().data(), a.tree.nodes().size() * sizeof(a.tree.nodes()[0])) != 0)) {
        return ::testing::AssertionFailure() << "the wide trees differ";
    }
    if (!(a.corners == b.corners) || a.leafFirstTriangle != b.leafFirstTriangle) {
        return ::testing::AssertionFailure() << "the corner rows differ";
    }
    return ::testing::AssertionSuccess();
}

}  // namespace

TEST(SceneBuilder, MeshesBuiltSideBySideAreTheMeshesBuiltInTurn) {
    const std::unique_ptr<Scene> one = buildWith(1);
    for (const int threads : {2, 3}) {
        SCOPED_TRACE(std::to_string(threads) + " threads");
        const std::unique_ptr<Scene> other = buildWith(threads);
        ASSERT_EQ(one->objects().size(), other->objects().size());
        for (std::size_t i = 0; i < one->objects().size(); ++i) {
            SCOPED_TRACE("object " + std::to_string(i));
            const auto* a = dynamic_cast<const TriangleSoup*>(one->objects()[i].get());
            const auto* b = dynamic_cast<const TriangleSoup*>(other->objects()[i].get());
            ASSERT_NE(a, nullptr);
            ASSERT_NE(b, nullptr);
            ASSERT_EQ(a->triangleCount(), b->triangleCount());
            ASSERT_EQ(a->parts().isa, b->parts().isa);
            EXPECT_TRUE(sameBlocks(a->parts().narrow, b->parts().narrow));
            EXPECT_TRUE(sameBlocks(a->parts().wide, b->parts().wide));
            for (std::size_t t = 0; t < a->triangleCount(); ++t) {
                ASSERT_EQ(a->parts().shading[t].vertices, b->parts().shading[t].vertices) << "triangle " << t;
            }
        }
    }
    // In record order: the cube's 12 triangles first, the copy of the icosphere last.
    ASSERT_EQ(one->objects().size(), 5u);
    EXPECT_EQ(one->objects()[0]->triangleCount(), 12u);
    EXPECT_EQ(one->objects()[4]->triangleCount(), one->objects()[1]->triangleCount());
}
