#include "tessera/io/ObjLoader.hpp"

#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/TextureFile.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace tessera {

namespace fs = std::filesystem;

namespace {

glm::vec3 toVec3(const tinyobj::real_t* v) {
    return {v[0], v[1], v[2]};
}

float maxComponent(const glm::vec3& c) {
    return std::max(c.x, std::max(c.y, c.z));
}

// MTL illumination models (Wavefront MTL specification): 3 and 5 add ray-traced reflection, 4, 6
// and 7 add refraction ("glass"); the others are local models.
bool isMirrorIllum(int illum) {
    return illum == 3 || illum == 5;
}
bool isGlassIllum(int illum) {
    return illum == 4 || illum == 6 || illum == 7;
}

// Where tinyobjloader keeps each kind's file name and options (it reads the statements of
// textureMapKinds(), an alias into the same member), by MapSlot.
struct TinyobjMap {
    std::string tinyobj::material_t::*name;
    tinyobj::texture_option_t tinyobj::material_t::*options;
};

const TinyobjMap& tinyobjMap(MapSlot slot) {
    using tinyobj::material_t;
    static const std::array<TinyobjMap, mapSlotCount> members = {{
        {&material_t::diffuse_texname, &material_t::diffuse_texopt},
        {&material_t::ambient_texname, &material_t::ambient_texopt},
        {&material_t::specular_texname, &material_t::specular_texopt},
        {&material_t::specular_highlight_texname, &material_t::specular_highlight_texopt},
        {&material_t::roughness_texname, &material_t::roughness_texopt},
        {&material_t::normal_texname, &material_t::normal_texopt},
        {&material_t::bump_texname, &material_t::bump_texopt},
        {&material_t::alpha_texname, &material_t::alpha_texopt},
    }};
    return members[static_cast<std::size_t>(slot)];
}

// An MTL material as its exporters mean it (docs/scene-format.md, "MTL materials", which has the
// rules as a table). Exporters such as Maya's write a glass illum (4) with Ni 1, Tf 1 and d 1 on
// every material; importers render those opaque, so tessera takes glass only where the index of
// refraction says light bends, and dissolve (d < 1, Tr > 0) as light passing straight through.
// `hasTransmissionFilter`: the material states Tf (tinyobjloader gives 0 for an absent Tf).
Material materialFromMtl(const tinyobj::material_t& mtl, const std::string& name, bool hasTransmissionFilter) {
    Material m;
    m.name = name;
    m.diffuse = glm::clamp(toVec3(mtl.diffuse), 0.0f, 1.0f);
    // tessera's ambient term is ambient_light * ambient * albedo, so Ka becomes Ka / Kd, clamped to
    // [0, 1] (Ka = Kd, the usual export, takes the full ambient light; Ka = 0 takes none).
    const glm::vec3 ka = glm::max(toVec3(mtl.ambient), 0.0f);
    for (int i = 0; i < 3; ++i) {
        m.ambient[i] = m.diffuse[i] > 0.0f ? std::min(1.0f, ka[i] / m.diffuse[i]) : 1.0f;
    }
    m.specular = glm::clamp(toVec3(mtl.specular), 0.0f, 1.0f);
    m.shininess = std::clamp(static_cast<float>(mtl.shininess), 0.0f, 1e6f);
    m.ior = std::isfinite(mtl.ior) && mtl.ior > 0.0f ? mtl.ior : 1.0f;
    m.emission = glm::max(toVec3(mtl.emission), 0.0f);
    const float dissolve = std::clamp(static_cast<float>(mtl.dissolve), 0.0f, 1.0f);  // d, or 1 - Tr
    if (isGlassIllum(mtl.illum) && m.ior != 1.0f) {
        m.transparency = dissolve < 1.0f ? 1.0f - dissolve : 1.0f;  // glass
    } else if (dissolve < 1.0f) {
        m.transparency = 1.0f - dissolve;  // dissolve: the light that passes is not bent
        m.ior = 1.0f;
    }
    if (m.transparency > 0.0f && hasTransmissionFilter) {
        m.transmissionFilter = glm::clamp(toVec3(mtl.transmittance), 0.0f, 1.0f);
    }
    if (isMirrorIllum(mtl.illum)) {
        m.reflectivity = std::min(maxComponent(m.specular), 1.0f - m.transparency);
    }
    for (const TextureMapKind& kind : textureMapKinds()) {
        m.mapFiles[static_cast<std::size_t>(kind.slot)] = mtl.*tinyobjMap(kind.slot).name;
    }
    m.bumpScale = std::isfinite(mtl.bump_texopt.bump_multiplier) ? static_cast<float>(mtl.bump_texopt.bump_multiplier) : 1.0f;
    return m;
}

// The first MTL the OBJ text names (mtllib), whose folder its texture names are relative to, as a
// path beside `objPath`; "" if none.
std::string mtlPathOf(const std::string& objText, const std::string& objPath) {
    std::istringstream in(objText);
    std::string line;
    const fs::path objFolder = fs::path(objPath).parent_path();
    while (std::getline(in, line)) {
        std::istringstream tokens(line);
        std::string keyword;
        tokens >> keyword;
        if (keyword == "mtllib") {
            std::string name;
            std::getline(tokens >> std::ws, name);
            while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) {
                name.pop_back();
            }
            std::replace(name.begin(), name.end(), '\\', '/');
            return (objFolder / fs::path(name)).lexically_normal().string();
        }
    }
    return "";
}

// Records the image maps of `mtl` (material `index` of the scene) as requests, finding each file
// relative to the MTL's folder.
void requestMaps(const tinyobj::material_t& mtl, int index, const std::string& folder, const std::string& mtlPath,
                 std::vector<TextureRequest>& requests, Warnings& warnings) {
    for (const TextureMapKind& kind : textureMapKinds()) {
        const std::string& name = mtl.*tinyobjMap(kind.slot).name;
        const tinyobj::texture_option_t& options = mtl.*tinyobjMap(kind.slot).options;
        if (name.empty()) {
            continue;
        }
        TextureRequest request;
        request.material = index;
        request.slot = kind.slot;
        request.written = name;
        request.source = mtlPath;
        request.where = "material " + quotedText(mtl.name) + ", " + kind.mtlKeyword;
        TextureMatch match = TextureMatch::exact;
        request.path = findTextureFile(folder, name, match);
        if (!request.path.empty()) {
            if (auto warning = textureMatchWarning(readable(mtlPath) + ": " + request.where, name, request.path, match)) {
                warnings.push_back(std::move(*warning));
            }
        }
        request.space = options.colorspace == "linear"                                 ? ColorSpace::linear
                        : options.colorspace == "sRGB" || options.colorspace == "srgb" ? ColorSpace::srgb
                                                                                       : kind.colorSpace;
        request.mapping.scale = {options.scale[0], options.scale[1]};
        request.mapping.offset = {options.origin_offset[0], options.origin_offset[1]};
        request.mapping.wrap = options.clamp ? WrapMode::clamp : WrapMode::repeat;
        if (!(std::isfinite(request.mapping.scale.x) && std::isfinite(request.mapping.scale.y) &&
              request.mapping.scale.x != 0.0f && request.mapping.scale.y != 0.0f &&
              std::isfinite(request.mapping.offset.x) && std::isfinite(request.mapping.offset.y))) {
            warnings.push_back({"maps have a zero or non-finite -s or a non-finite -o and are used without them",
                                quotedText(mtl.name) + " " + kind.mtlKeyword,
                                readable(mtlPath) + ": " + request.where +
                                    ": -s must be finite and non-zero and -o finite; the map is used without them"});
            request.mapping = TextureMapping{{1.0f, 1.0f}, {0.0f, 0.0f}, request.mapping.wrap};
        }
        requests.push_back(std::move(request));
    }
}

// One vertex of the indexed mesh: a distinct combination of the file's indices.
struct VertexKey {
    int position;
    int normal;
    int uv;
    bool operator==(const VertexKey& other) const {
        return position == other.position && normal == other.normal && uv == other.uv;
    }
};
struct VertexKeyHash {
    std::size_t operator()(const VertexKey& k) const {
        std::size_t h = std::hash<int>()(k.position);
        h = h * 1000003u ^ std::hash<int>()(k.normal);
        return h * 1000003u ^ std::hash<int>()(k.uv);
    }
};

// tinyobjloader's messages end in newlines and may hold several lines; this splits them.
std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> result;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty()) {
            result.push_back(line);
        }
    }
    return result;
}

// The largest index magnitude an OBJ face may use: tinyobjloader keeps indices in an int, and a
// larger number would wrap around (4294967295 would become -1, the previous vertex) unnoticed.
constexpr long long maxObjIndex = std::numeric_limits<int>::max();

// Throws an input error naming the line and column of a face corner ("12/5/3", "-1//2") whose
// vertex, texture coordinate or normal index lies beyond what an int holds. The indices' relation
// to the vertices read is checked after parsing, where the counts are known.
void checkFaceIndexRange(const std::string& corner, const std::string& sourceName, std::size_t lineNumber,
                         std::size_t column) {
    std::size_t start = 0;
    while (start <= corner.size()) {
        const std::size_t slash = std::min(corner.find('/', start), corner.size());
        const std::string index = corner.substr(start, slash - start);
        const std::size_t firstDigit = !index.empty() && (index[0] == '-' || index[0] == '+') ? 1 : 0;
        const std::size_t digits = index.find_first_not_of("0123456789", firstDigit);
        const std::string magnitude = index.substr(firstDigit, digits == std::string::npos ? std::string::npos
                                                                                            : digits - firstDigit);
        // More than 19 digits overflow long long itself; any that many are out of range anyway.
        if (!magnitude.empty() && (magnitude.size() > 19 || std::stoll(magnitude) > maxObjIndex)) {
            throw inputError(sourceName, "line " + std::to_string(lineNumber) + ", column " + std::to_string(column + start),
                             "face index " + quotedText(index) + " is out of range: an OBJ index must lie within +-" +
                                 std::to_string(maxObjIndex));
        }
        start = slash + 1;
    }
}

// tinyobjloader reads "nan" and "inf" as 0 without a word, so the loader checks every number of the
// v, vn and vt lines itself first, which also lets it name the line. Returns the triangles the
// faces will make (a polygon of n corners makes n - 2), so that a file too large for memory fails
// before tinyobjloader spends that memory. A face of fewer than three corners gets a warning that
// names its line (tinyobjloader drops such faces, with a warning that names nothing). The box around
// the positions comes with it, for the automatic camera of a preview.
struct ObjScan {
    std::uint64_t triangles = 0;
    AABB positions;
};

ObjScan prescan(const std::string& text, const std::string& sourceName, Warnings& warnings) {
    std::istringstream in(text);
    std::string line;
    std::size_t lineNumber = 0;
    std::size_t counts[3] = {0, 0, 0};  // positions, normals, texture coordinates seen so far
    const char* names[3] = {"vertex", "normal", "texture coordinate"};
    ObjScan scan;
    while (std::getline(in, line)) {
        ++lineNumber;
        std::istringstream tokens(line);
        std::string keyword;
        tokens >> keyword;
        if (keyword == "f") {
            std::uint64_t corners = 0;
            std::string token;
            std::size_t searchFrom = line.find('f');
            while (tokens >> token && token[0] != '#') {
                ++corners;
                searchFrom = line.find(token, searchFrom);
                checkFaceIndexRange(token, sourceName, lineNumber, searchFrom + 1);
                searchFrom += token.size();
            }
            if (corners < 3) {
                warnings.push_back({"faces of fewer than three vertices were skipped",
                                    sourceName + " line " + std::to_string(lineNumber),
                                    sourceName + ": line " + std::to_string(lineNumber) + ": skipped a face of " +
                                        std::to_string(corners) + " vertices"});
            } else {
                scan.triangles += corners - 2;
            }
            continue;
        }
        const int kind = keyword == "v" ? 0 : keyword == "vn" ? 1 : keyword == "vt" ? 2 : -1;
        if (kind < 0) {
            continue;
        }
        ++counts[kind];
        std::string token;
        glm::vec3 position(0.0f);
        int coordinate = 0;
        while (tokens >> token) {
            if (token[0] == '#') {
                break;
            }
            char* end = nullptr;
            const double value = std::strtod(token.c_str(), &end);
            const bool number = end != token.c_str() && *end == '\0';
            if (!number || !std::isfinite(value) || std::fabs(value) > static_cast<double>(std::numeric_limits<float>::max())) {
                throw inputError(sourceName, "line " + std::to_string(lineNumber),
                                 std::string(names[kind]) + " " + std::to_string(counts[kind]) + ": " + quotedText(token) +
                                     " is not a finite number");
            }
            if (coordinate < 3) {
                position[coordinate++] = static_cast<float>(value);
            }
        }
        if (kind == 0) {
            scan.positions.grow(position);
        }
    }
    return scan;
}

// The materials of an MTL text that state a transmission filter (Tf, or its older name Kt), which
// tinyobjloader cannot tell from an absent one.
void findTransmissionFilters(const std::string& mtlText, std::set<std::string>& materials) {
    std::istringstream in(mtlText);
    std::string line;
    std::string current;
    while (std::getline(in, line)) {
        std::istringstream tokens(line);
        std::string keyword;
        tokens >> keyword;
        if (keyword == "newmtl") {
            std::getline(tokens >> std::ws, current);
            while (!current.empty() && std::isspace(static_cast<unsigned char>(current.back()))) {
                current.pop_back();
            }
        } else if (keyword == "Tf" || keyword == "Kt") {
            materials.insert(current);
        }
    }
}

// tinyobjloader's hook for the files of mtllib lines, served from an MtlSource.
class MtlSourceReader : public tinyobj::MaterialReader {
public:
    explicit MtlSourceReader(const MtlSource& source) : source_(source) {}

    // Whether material `name` of the MTL files read so far states Tf.
    bool hasTransmissionFilter(const std::string& name) const { return withTransmissionFilter_.count(name) > 0; }

    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* materialMap, std::string* warning, std::string* error) override {
        std::string problem;
        const std::optional<std::string> text = source_(name, problem);
        if (!text) {
            *warning += "material file " + quotedText(name) + " " + problem + "\n";
            return false;
        }
        std::istringstream in(*text);
        tinyobj::LoadMtl(materialMap, materials, &in, warning, error);
        findTransmissionFilters(*text, withTransmissionFilter_);
        return true;
    }

private:
    const MtlSource& source_;
    std::set<std::string> withTransmissionFilter_;
};

}  // namespace

MtlSource mtlFilesIn(const std::string& folder) {
    return [folder](const std::string& name, std::string& problem) -> std::optional<std::string> {
        try {
            return readInputFile((fs::path(folder) / name).string(), mtlFileInput);
        } catch (const Error& error) {
            problem = "cannot be used: " + std::string(error.what());
            return std::nullopt;
        }
    };
}

Mesh loadObj(const std::string& path, const ObjOptions& options, int defaultMaterial, Scene& scene,
             Warnings& warnings) {
    return loadObjText(readInputFile(path, objFileInput), path, mtlFilesIn(fs::path(path).parent_path().string()),
                       options, defaultMaterial, scene, warnings);
}

AABB objPositionBounds(const std::string& path) {
    Warnings ignored;  // loading the file again reports them
    return prescan(readInputFile(path, objFileInput), path, ignored).positions;
}

Mesh loadObjText(const std::string& text, const std::string& sourceName, const MtlSource& mtlFiles,
                 const ObjOptions& options, int defaultMaterial, Scene& scene, Warnings& warnings) {
    const std::string path = readable(sourceName);  // names the file in messages
    const std::uint64_t triangleCount = prescan(text, path, warnings).triangles;
    const std::uint64_t total = options.trianglesBefore + triangleCount;
    if (total > options.memory.triangleLimit()) {
        throw inputError(path, "", "too large for memory: " + options.memory.describeNeed(total) +
                                       " (this file's faces and the scene's meshes before it)");
    }

    // tinyobjloader's own triangulation silently drops a polygon with an index out of range; the
    // loader splits polygons itself after checking every index.
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warning;
    std::string error;
    std::istringstream in(text);
    MtlSourceReader mtlReader(mtlFiles);
    const bool parsed = tinyobj::LoadObj(&attrib, &shapes, &materials, &warning, &error, &in, &mtlReader,
                                         /*triangulate=*/false, /*default_vcols_fallback=*/false);
    // The prescan has reported the degenerate faces, with their lines.
    std::string tinyobjWarnings;
    for (const std::string& line : lines(warning)) {
        if (line != "Degenerated face found" && line != ".") {
            tinyobjWarnings += line + "\n";
        }
    }
    addTinyobjWarnings(path, tinyobjWarnings, warnings);
    if (!parsed) {
        const std::vector<std::string> errors = lines(error);
        throw inputError(path, "", errors.empty() ? "cannot be parsed as OBJ" : readable(errors.front()));
    }

    const auto positionCount = static_cast<int>(attrib.vertices.size() / 3);
    const auto normalCount = static_cast<int>(attrib.normals.size() / 3);
    const auto uvCount = static_cast<int>(attrib.texcoords.size() / 2);

    // Materials: the MTL's, unless the scene names one for the whole mesh.
    std::vector<int> sceneMaterial;
    const std::string fileName = fs::path(sourceName).filename().string();
    if (options.materialOverride < 0) {
        const std::string mtlPath = mtlPathOf(text, sourceName);
        const std::string folder = fs::path(mtlPath).parent_path().string();
        for (const tinyobj::material_t& mtl : materials) {
            Material material =
                materialFromMtl(mtl, fileName + "/" + mtl.name, mtlReader.hasTransmissionFilter(mtl.name));
            material.normalConvention = options.normalConvention;
            const int index = scene.addMaterial(std::move(material));
            sceneMaterial.push_back(index);
            if (options.textureRequests != nullptr) {
                requestMaps(mtl, index, folder, mtlPath, *options.textureRequests, warnings);
            }
        }
    }

    Mesh mesh;
    std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> vertexOf;
    std::vector<int> positionOfVertex;
    bool anyFileNormal = false;
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (std::size_t face = 0; face < shape.mesh.num_face_vertices.size(); ++face) {
            const std::size_t corners = shape.mesh.num_face_vertices[face];
            const std::string where = "object " + quotedText(shape.name) + ", face " + std::to_string(face + 1);
            std::vector<std::uint32_t> polygon(corners);
            for (std::size_t c = 0; c < corners; ++c) {
                const tinyobj::index_t& index = shape.mesh.indices[offset + c];
                if (index.vertex_index < 0) {
                    // tinyobjloader has already turned a relative index (-k: the k-th vertex back) into
                    // an absolute one; below zero it reached before the first vertex.
                    throw inputError(path, where, "a relative vertex index is out of range: it reaches " +
                                                      std::to_string(-index.vertex_index) +
                                                      " before the first vertex (the file has " +
                                                      std::to_string(positionCount) + " vertices)");
                }
                if (index.vertex_index >= positionCount) {
                    throw inputError(path, where, "vertex index " + std::to_string(index.vertex_index + 1) +
                                                      " is out of range (the file has " + std::to_string(positionCount) +
                                                      " vertices)");
                }
                if (index.normal_index >= normalCount || index.normal_index < -1) {
                    throw inputError(path, where, "normal index " + std::to_string(index.normal_index + 1) +
                                                      " is out of range (the file has " + std::to_string(normalCount) +
                                                      " normals)");
                }
                if (index.texcoord_index >= uvCount || index.texcoord_index < -1) {
                    throw inputError(path, where, "texture coordinate index " + std::to_string(index.texcoord_index + 1) +
                                                      " is out of range (the file has " + std::to_string(uvCount) +
                                                      " texture coordinates)");
                }
                anyFileNormal = anyFileNormal || index.normal_index >= 0;
                const VertexKey key{index.vertex_index, index.normal_index, index.texcoord_index};
                const auto [found, inserted] = vertexOf.emplace(key, static_cast<std::uint32_t>(mesh.positions.size()));
                if (inserted) {
                    mesh.positions.push_back(toVec3(&attrib.vertices[3 * static_cast<std::size_t>(key.position)]));
                    positionOfVertex.push_back(key.position);
                }
                polygon[c] = found->second;
            }
            offset += corners;
            const int fileMaterial = shape.mesh.material_ids.empty() ? -1 : shape.mesh.material_ids[face];
            int material = defaultMaterial;
            if (options.materialOverride >= 0) {
                material = options.materialOverride;
            } else if (fileMaterial >= 0 && fileMaterial < static_cast<int>(sceneMaterial.size())) {
                material = sceneMaterial[static_cast<std::size_t>(fileMaterial)];
            }
            // A fan from the first corner: exact for the convex polygons that OBJ exporters write.
            for (std::size_t c = 1; c + 1 < corners; ++c) {
                mesh.triangles.push_back({polygon[0], polygon[c], polygon[c + 1]});
                mesh.materials.push_back(material);
            }
        }
    }
    if (mesh.triangles.empty()) {
        throw inputError(path, "", "has no triangles");
    }

    // Per-vertex attributes, in the order the vertices were made.
    std::vector<VertexKey> keys(mesh.positions.size());
    for (const auto& [key, vertex] : vertexOf) {
        keys[vertex] = key;
    }
    const bool anyUv = std::any_of(keys.begin(), keys.end(), [](const VertexKey& k) { return k.uv >= 0; });
    if (anyUv) {
        mesh.uvs.reserve(keys.size());
        for (const VertexKey& k : keys) {
            mesh.uvs.push_back(k.uv >= 0 ? glm::vec2(attrib.texcoords[2 * static_cast<std::size_t>(k.uv)],
                                                     attrib.texcoords[2 * static_cast<std::size_t>(k.uv) + 1])
                                         : glm::vec2(0.0f));
        }
    }
    if (anyFileNormal || options.smooth) {
        // Smooth normals are computed over the file's positions, so that vertices split by a uv seam
        // still share one normal.
        std::vector<glm::vec3> smoothByPosition;
        if (options.smooth) {
            std::vector<glm::vec3> filePositions(static_cast<std::size_t>(positionCount));
            for (int i = 0; i < positionCount; ++i) {
                filePositions[static_cast<std::size_t>(i)] = toVec3(&attrib.vertices[3 * static_cast<std::size_t>(i)]);
            }
            std::vector<std::array<std::uint32_t, 3>> byPosition;
            byPosition.reserve(mesh.triangles.size());
            for (const auto& t : mesh.triangles) {
                byPosition.push_back({static_cast<std::uint32_t>(positionOfVertex[t[0]]),
                                      static_cast<std::uint32_t>(positionOfVertex[t[1]]),
                                      static_cast<std::uint32_t>(positionOfVertex[t[2]])});
            }
            smoothByPosition = angleWeightedNormals(filePositions, byPosition);
        }
        mesh.normals.reserve(keys.size());
        for (std::size_t v = 0; v < keys.size(); ++v) {
            const VertexKey& k = keys[v];
            glm::vec3 n(0.0f);
            if (k.normal >= 0) {
                n = toVec3(&attrib.normals[3 * static_cast<std::size_t>(k.normal)]);
            } else if (options.smooth) {
                n = smoothByPosition[static_cast<std::size_t>(k.position)];
            }
            mesh.normals.push_back(n);
        }
    }
    return mesh;
}

}  // namespace tessera
