#include "tessera/io/ObjectReaders.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/MaterialReader.hpp"
#include "tessera/io/MeshCache.hpp"
#include "tessera/io/ObjLoader.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

namespace tessera {

using nlohmann::json;

namespace {

// What an object's reader works with: its parameters, the space its positions are read into, and
// the file (its materials, its memory budget, what is recorded so far).
struct ObjectContext {
    Parameters& parameters;
    RenderSpace space;
    SceneFile& file;
};

// Reads one object type's keys and records the object. Contract: it calls finish() on the
// parameters once it has asked for every key, before any work they ask for (reading a file, making
// a mesh), so that a misspelled key is reported before that work can fail.
using ObjectReader = ObjectRecord (*)(ObjectContext&);

// The material the object names; objects without one share a plain diffuse material.
int materialFor(ObjectContext& context) {
    Parameters& p = context.parameters;
    Scene& scene = context.file.description.scene;
    if (!p.has("material")) {
        const int existing = scene.findMaterial("");
        return existing >= 0 ? existing : scene.addMaterial(Material{});
    }
    const std::string name = p.string("material");
    const int index = scene.findMaterial(name);
    if (index < 0 || name.empty()) {
        std::vector<std::string> names;
        for (const Material& material : scene.materials()) {
            if (!material.name.empty()) {
                names.push_back(material.name);
            }
        }
        p.fail(p.at("material"), "unknown material " + quotedText(name) + suggestion(name, names));
    }
    return index;
}

// Fails, before the mesh is made, when `triangles` more would not fit the memory budget.
void checkFits(std::uint64_t triangles, const ObjectContext& context) {
    const MemoryBudget& budget = context.file.memory;
    const std::uint64_t total = context.file.recordedTriangles() + triangles;
    if (total > budget.triangleLimit()) {
        context.parameters.fail(context.parameters.path(), "too large for memory: " + budget.describeNeed(total) +
                                                               " (the scene's meshes up to here)");
    }
}

glm::vec3 center(ObjectContext& context) {
    return context.parameters.position("center", glm::dvec3(0.0), context.space);
}

ObjectRecord shape(std::unique_ptr<Object> object, ObjectContext& context) {
    ObjectRecord record;
    record.shape = std::move(object);
    record.material = materialFor(context);
    context.parameters.finish();
    return record;
}

// The record of a generated mesh, whose reader has asked for everything but "cull_backfaces";
// `make` makes the mesh once the parameters are finished.
template <class MakeMesh>
ObjectRecord generatedMesh(int material, ObjectContext& context, std::uint64_t triangles, MakeMesh&& make) {
    ObjectRecord record;
    record.material = material;
    record.cullBackfaces = context.parameters.boolean("cull_backfaces", false);
    context.parameters.finish();
    checkFits(triangles, context);
    record.mesh = make();
    return record;
}

ObjectRecord readSphere(ObjectContext& context) {
    const float radius = context.parameters.number("radius", 1.0f, Range::positive());
    return shape(std::make_unique<Sphere>(center(context), radius), context);
}

ObjectRecord readPlane(ObjectContext& context) {
    Parameters& p = context.parameters;
    const glm::vec3 normal = p.vec3("normal", glm::vec3(0.0f, 1.0f, 0.0f));
    if (!(glm::dot(normal, normal) > 0.0f)) {
        p.fail(p.at("normal"), "must not be zero");
    }
    return shape(std::make_unique<Plane>(p.position("point", glm::dvec3(0.0), context.space), normal), context);
}

ObjectRecord readCone(ObjectContext& context) {
    Parameters& p = context.parameters;
    const glm::vec3 axis = p.vec3("axis", glm::vec3(0.0f, 1.0f, 0.0f));
    if (!(glm::dot(axis, axis) > 0.0f)) {
        p.fail(p.at("axis"), "must not be zero");
    }
    const float height = p.number("height", 1.0f, Range::positive());
    const float radius = p.number("radius", 1.0f, Range::positive());
    return shape(std::make_unique<Cone>(center(context), axis, radius, height), context);
}

// A mesh from an OBJ file. A file that an earlier object read with the same key (ObjFileKey) is not
// read again: the record refers to that object's (meshOf), whose built mesh buildScene shares.
ObjectRecord readObjMesh(ObjectContext& context) {
    Parameters& p = context.parameters;
    SceneFile& file = context.file;
    ObjFileKey key;
    key.normalConvention = readNormalConvention(p);
    key.smooth = p.boolean("smooth", false);
    if (p.has("material")) {
        key.materialOverride = materialFor(context);
    }
    ObjectRecord record;
    record.cullBackfaces = p.boolean("cull_backfaces", false);
    key.cullBackfaces = record.cullBackfaces;
    key.defaultMaterial = key.materialOverride >= 0 ? key.materialOverride : materialFor(context);
    key.path = file.resolve(p.string("file"));
    key.spaceOrigin = {context.space.worldOrigin.x, context.space.worldOrigin.y, context.space.worldOrigin.z};
    p.finish();
    const auto [earlier, first] = file.objFiles.emplace(key, file.objects.size());
    if (!first) {
        record.meshOf = earlier->second;  // no triangles more: the objects share one mesh
        return record;
    }
    ObjOptions obj;
    obj.textureRequests = &file.textureRequests;
    obj.normalConvention = key.normalConvention;
    obj.smooth = key.smooth;
    obj.materialOverride = key.materialOverride;
    obj.memory = file.memory;
    obj.trianglesBefore = file.recordedTriangles();
    const MtlSource mtlFiles = mtlFilesIn(std::filesystem::path(key.path).parent_path().string());
    std::optional<MeshCacheKey> cacheKey;
    if (file.meshCache.enabled()) {
        cacheKey = MeshCache::keyOf(key.path, obj, file.description.tree, context.space.worldOrigin);
    }
    if (cacheKey) {
        if (std::optional<CachedMesh> cached = file.meshCache.find(*cacheKey, mtlFiles, file.description.notes)) {
            checkFits(cached->triangleCount(), context);
            Warnings& warnings = file.description.warnings;
            warnings.insert(warnings.end(), cached->textWarnings.begin(), cached->textWarnings.end());
            const std::vector<int> sceneMaterials =
                obj.materialOverride < 0
                    ? addObjMaterials(cached->materialFiles, key.path, obj, file.description.scene, warnings)
                    : std::vector<int>{};
            record.shape =
                cached->makeSoup(sceneMaterials, key.defaultMaterial, record.cullBackfaces, file.description.triangleTest);
            return record;
        }
    }
    ObjLoadDetails details;
    obj.details = &details;
    const std::string objText = readInputFile(key.path, objFileInput);
    if (cacheKey) {
        cacheKey->setContent(objText);  // what the mesh is made from, should the file have changed since
    }
    record.mesh = loadObjText(objText, key.path, mtlFiles, obj, key.defaultMaterial, file.description.scene,
                              file.description.warnings);
    for (glm::vec3& position : record.mesh.positions) {
        position = context.space.fromWorld(glm::dvec3(position));
        if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z)) {
            p.fail(p.at("file"), "a vertex is too far from the camera's eye to be represented in single precision");
        }
    }
    if (cacheKey) {
        record.built = [cache = file.meshCache, cacheKey = *cacheKey, details = std::move(details),
                        fallback = key.defaultMaterial, notes = &file.description.notes](const TriangleSoup& soup) {
            cache.store(cacheKey, details, fallback, soup, *notes);
        };
    }
    return record;
}

ObjectRecord readIcosphere(ObjectContext& context) {
    Parameters& p = context.parameters;
    const int material = materialFor(context);
    const auto subdivisions = static_cast<int>(p.integer("subdivisions", 3, 0, 10));
    const bool smooth = p.boolean("smooth", true);
    const float radius = p.number("radius", 1.0f, Range::positive());
    const glm::vec3 at = center(context);
    return generatedMesh(material, context, icosphereTriangleCount(subdivisions),
                         [&] { return makeIcosphere(subdivisions, at, radius, smooth, material); });
}

ObjectRecord readCube(ObjectContext& context) {
    Parameters& p = context.parameters;
    const int material = materialFor(context);
    const glm::vec3 size = p.numberOrVec3("size", 1.0f);
    if (!(size.x > 0.0f && size.y > 0.0f && size.z > 0.0f)) {
        p.fail(p.at("size"), "must be > 0 on every axis");
    }
    const glm::vec3 at = center(context);
    return generatedMesh(material, context, cubeTriangleCount(), [&] { return makeCube(at, size, material); });
}

ObjectRecord readGrid(ObjectContext& context) {
    Parameters& p = context.parameters;
    const int material = materialFor(context);
    const glm::vec2 size = p.numberOrPair("size", 1.0f);
    const glm::vec2 cells = p.numberOrPair("cells", 1.0f);
    if (!(size.x > 0.0f && size.y > 0.0f)) {
        p.fail(p.at("size"), "must be > 0");
    }
    if (!(cells.x >= 1.0f && cells.y >= 1.0f && cells.x <= 4096.0f && cells.y <= 4096.0f) ||
        cells.x != std::floor(cells.x) || cells.y != std::floor(cells.y)) {
        p.fail(p.at("cells"), "must be whole numbers in [1, 4096]");
    }
    const glm::vec3 at = center(context);
    const auto cellsX = static_cast<int>(cells.x);
    const auto cellsZ = static_cast<int>(cells.y);
    return generatedMesh(material, context, gridTriangleCount(cellsX, cellsZ),
                         [&] { return makeGrid(at, size.x, size.y, cellsX, cellsZ, material); });
}

// A profile of [r, y] points: at least two, r >= 0, none equal to the one before it.
std::vector<glm::vec2> readProfile(Parameters& p) {
    p.require("profile");
    const json& list = *p.value("profile");
    const std::string at = p.at("profile");
    if (!list.is_array() || list.size() < 2) {
        p.fail(at, "expected an array of at least 2 [r, y] points, got " + describeJson(list));
    }
    std::vector<glm::vec2> profile;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string pointAt = at + "/" + std::to_string(i);
        const json& point = list[i];
        if (!point.is_array() || point.size() != 2) {
            p.fail(pointAt, "expected an [r, y] pair, got " + describeJson(point));
        }
        const glm::vec2 ry(finiteFloat(point[0], pointAt + "/0", p.source()),
                           finiteFloat(point[1], pointAt + "/1", p.source()));
        if (ry.x < 0.0f) {
            p.fail(pointAt + "/0", "the radius must be >= 0");
        }
        if (!profile.empty() && ry == profile.back()) {
            p.fail(pointAt, "repeats the point before it");
        }
        profile.push_back(ry);
    }
    return profile;
}

ObjectRecord readLathe(ObjectContext& context) {
    Parameters& p = context.parameters;
    const int material = materialFor(context);
    const std::vector<glm::vec2> profile = readProfile(p);
    const int segments = static_cast<int>(p.integer("segments", 32, 3, 4096));
    const glm::vec3 at = center(context);
    const bool smooth = p.boolean("smooth", true);
    return generatedMesh(material, context, latheTriangleBound(profile.size(), segments),
                         [&] { return makeLathe(profile, segments, at, smooth, material); });
}

// The material of an object that a scene file declares as a light: black but for its emission
// (it reflects nothing), named by the object's place in the file for `tessera info`.
int lightMaterial(ObjectContext& context) {
    Parameters& p = context.parameters;
    p.require("emission");
    Material material;
    material.name = p.string("type") + " " + p.path();
    material.ambient = glm::vec3(0.0f);
    material.diffuse = glm::vec3(0.0f);
    material.specular = glm::vec3(0.0f);
    material.emission = p.color("emission", glm::vec3(0.0f));
    return context.file.description.scene.addMaterial(material);
}

// A parallelogram that emits on the side edge1 x edge2 points to: corner, corner + edge1,
// corner + edge1 + edge2, corner + edge2, as two triangles.
ObjectRecord readQuadLight(ObjectContext& context) {
    Parameters& p = context.parameters;
    p.require("corner");
    p.require("edge1");
    p.require("edge2");
    const glm::vec3 corner = p.position("corner", glm::dvec3(0.0), context.space);
    const glm::vec3 edge1 = p.vec3("edge1", glm::vec3(0.0f));
    const glm::vec3 edge2 = p.vec3("edge2", glm::vec3(0.0f));
    const glm::vec3 normal = glm::cross(edge1, edge2);
    if (!(glm::dot(normal, normal) > 0.0f)) {
        p.fail(p.at("edge2"), "must not be zero or parallel to edge1 (the quad would have no area)");
    }
    const int material = lightMaterial(context);
    p.finish();
    checkFits(2, context);
    ObjectRecord record;
    record.mesh.positions = {corner, corner + edge1, corner + edge1 + edge2, corner + edge2};
    record.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    record.mesh.materials = {material, material};
    return record;
}

ObjectRecord readSphereLight(ObjectContext& context) {
    Parameters& p = context.parameters;
    const float radius = p.number("radius", 1.0f, Range::positive());
    auto sphere = std::make_unique<Sphere>(center(context), radius);
    ObjectRecord record;
    record.material = lightMaterial(context);
    p.finish();
    record.shape = std::move(sphere);
    return record;
}

struct ObjectType {
    const char* name;
    ObjectReader read;
};

// Every object type of the scene format, by the name its "type" gives.
constexpr ObjectType objectTypes[] = {
    {"sphere", readSphere}, {"plane", readPlane},         {"cone", readCone}, {"mesh", readObjMesh},
    {"icosphere", readIcosphere}, {"cube", readCube}, {"grid", readGrid}, {"lathe", readLathe},
    {"quad_light", readQuadLight}, {"sphere_light", readSphereLight},
};

// The triangles a generated mesh will have, read leniently from its JSON (0 where the full read
// will find the value wrong, or for types whose size is known only as they are made).
std::uint64_t generatedTriangles(const json& object) {
    if (!object.is_object() || !object.contains("type") || !object.at("type").is_string()) {
        return 0;
    }
    const std::string type = object.at("type").get<std::string>();
    const auto cells = [](const json& v) {
        return v.is_number() && v.get<double>() >= 1.0 && v.get<double>() <= 4096.0
                   ? static_cast<std::uint64_t>(v.get<double>())
                   : 0ull;
    };
    if (type == "icosphere" && object.contains("subdivisions") && object.at("subdivisions").is_number_integer()) {
        const auto subdivisions = object.at("subdivisions").get<std::int64_t>();
        return subdivisions >= 0 && subdivisions <= 10 ? icosphereTriangleCount(static_cast<int>(subdivisions)) : 0;
    }
    if (type == "grid" && object.contains("cells")) {
        const json& count = object.at("cells");
        if (count.is_number()) {
            return gridTriangleCount(cells(count), cells(count));
        }
        if (count.is_array() && count.size() == 2) {
            return gridTriangleCount(cells(count[0]), cells(count[1]));
        }
    }
    return 0;
}

// Fails before any mesh is made when the generated meshes (icosphere, grid) together would not fit
// the memory budget, at the first object that goes over. OBJ files are counted as they are read
// (loadObj); lathes and cubes as they are made.
void checkGeneratedMeshesFit(const json& objects, const SceneFile& file) {
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < objects.size(); ++i) {
        total += generatedTriangles(objects[i]);
        if (total > file.memory.triangleLimit()) {
            throw inputError(file.source, "/objects/" + std::to_string(i),
                             "too large for memory: " + file.memory.describeNeed(total) +
                                 " (the generated meshes up to here)");
        }
    }
}

}  // namespace

void readObjects(const json& objects, const std::vector<bool>& animated, SceneFile& file) {
    if (!objects.is_array()) {
        throw inputError(file.source, "/objects", "expected an array, got " + describeJson(objects));
    }
    checkGeneratedMeshesFit(objects, file);
    std::vector<std::string> typeNames;
    for (const ObjectType& type : objectTypes) {
        typeNames.emplace_back(type.name);
    }
    for (std::size_t i = 0; i < objects.size(); ++i) {
        Parameters p = file.parameters(objects[i], "/objects/" + std::to_string(i));
        if (!p.has("type")) {
            p.fail(p.path(), "missing key 'type'");
        }
        const std::string type = p.string("type");
        const ObjectType* reader = nullptr;
        for (const ObjectType& candidate : objectTypes) {
            if (type == candidate.name) {
                reader = &candidate;
            }
        }
        if (reader == nullptr) {
            p.fail(p.at("type"), "unknown object type " + quotedText(type) + suggestion(type, typeNames));
        }
        // Without a transform an object's positions are world positions; with one they are its own
        // (local) positions, and the transform carries them into render space. An animated object
        // is placed by a transform at every frame, so its positions stay local too.
        const bool transformed = p.has("transform") || animated[i];
        std::optional<Transform> transform;
        if (transformed) {
            const json none = json::object();
            const json* written = p.value("transform");
            Parameters parts = file.parameters(written ? *written : none, p.at("transform"));
            transform = readTransformParts(parts, file.description.renderSpace).toTransform();
        }
        ObjectContext context{p, transformed ? RenderSpace{} : file.description.renderSpace, file};
        ObjectRecord record = reader->read(context);
        record.transform = transform;
        file.record(std::move(record));
    }
}

// worldFromLocal = translate * rotate * scale, so renderFromLocal differs only in its translation.
TransformParts readTransformParts(Parameters& transform, const RenderSpace& space) {
    const glm::vec3 translate = transform.position("translate", glm::dvec3(0.0), space);
    const glm::vec3 rotate = transform.vec3("rotate", glm::vec3(0.0f));
    const glm::vec3 scale = transform.numberOrVec3("scale", 1.0f);
    if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f) {
        transform.fail(transform.at("scale"), "must not be zero on any axis");
    }
    transform.finish();
    return {translate, rotate, scale};
}

}  // namespace tessera
