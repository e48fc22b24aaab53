#include "tessera/io/ObjLoader.hpp"

#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/io/InputFile.hpp"
#include "tessera/io/TextureFile.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <streambuf>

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

// Whether a face corner ("12/5/3", "-1//2") may hold an index beyond what an int holds: a run of
// more than 9 digits (at most 999,999,999, all in range). checkFaceIndexRange then decides.
bool mayBeOutOfIntRange(const char* corner, const char* end) {
    int digits = 0;
    for (const char* c = corner; c < end; ++c) {
        if (*c >= '0' && *c <= '9') {
            if (++digits > 9) {
                return true;
            }
        } else {
            digits = 0;
        }
    }
    return false;
}

// Whitespace as the C locale's isspace has it (tinyobjloader's and the stream operators' tokens).
bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

// The tokens of one line, as `stream >> token` would give them: runs of characters other than
// whitespace.
class LineTokens {
public:
    LineTokens(const char* begin, const char* end) : next_(begin), end_(end) {}
    // The next token as [begin, end); false at the end of the line.
    bool next(const char*& begin, const char*& end) {
        while (next_ < end_ && isSpace(*next_)) {
            ++next_;
        }
        if (next_ == end_) {
            return false;
        }
        begin = next_;
        while (next_ < end_ && !isSpace(*next_)) {
            ++next_;
        }
        end = next_;
        return true;
    }
    // What follows the last token, from its next non-whitespace character to the end of the line.
    std::string rest() {
        while (next_ < end_ && isSpace(*next_)) {
            ++next_;
        }
        return std::string(next_, end_);
    }

private:
    const char* next_;
    const char* end_;
};

// The value of a number token of a v, vn or vt line, if it is a finite number within float's
// range: strtod's reading, which must take the whole token (std::from_chars, faster, reads a
// subset of strtod's syntax to the same value and is tried first).
std::optional<double> finiteNumber(const char* begin, const char* end) {
    double value = 0.0;
    const auto [stop, error] = std::from_chars(begin, end, value);
    if (error != std::errc() || stop != end) {
        const std::string token(begin, end);  // a '+', a hexadecimal float, an underflow, or no number
        char* parsedEnd = nullptr;
        value = std::strtod(token.c_str(), &parsedEnd);
        if (parsedEnd == token.c_str() || *parsedEnd != '\0') {
            return std::nullopt;
        }
    }
    if (!std::isfinite(value) || std::fabs(value) > static_cast<double>(std::numeric_limits<float>::max())) {
        return std::nullopt;
    }
    return value;
}

// tinyobjloader reads "nan" and "inf" as 0 without a word, so the loader checks every number of the
// v, vn and vt lines itself first, which also lets it name the line. Returns the triangles the
// faces will make (a polygon of n corners makes n - 2), so that a file too large for memory fails
// before tinyobjloader spends that memory. A face of fewer than three corners gets a warning that
// names its line (tinyobjloader drops such faces, with a warning that names nothing). The box around
// the positions comes with it, for the automatic camera of a preview, and the first mtllib line's
// file name, whose folder the MTL's texture names are relative to.
struct ObjScan {
    std::uint64_t triangles = 0;
    AABB positions;
    std::optional<std::string> firstMtllib;  // as written, trailing whitespace removed
};

ObjScan prescan(const std::string& text, const std::string& sourceName, Warnings& warnings) {
    std::size_t lineNumber = 0;
    std::size_t counts[3] = {0, 0, 0};  // positions, normals, texture coordinates seen so far
    const char* names[3] = {"vertex", "normal", "texture coordinate"};
    ObjScan scan;
    const char* const textEnd = text.data() + text.size();
    for (const char* line = text.data(); line < textEnd;) {
        const auto* newline = static_cast<const char*>(std::memchr(line, '\n', static_cast<std::size_t>(textEnd - line)));
        const char* const lineEnd = newline != nullptr ? newline : textEnd;
        const char* const lineStart = line;
        line = lineEnd + 1;
        ++lineNumber;
        LineTokens tokens(lineStart, lineEnd);
        const char* keyword = nullptr;
        const char* keywordEnd = nullptr;
        if (!tokens.next(keyword, keywordEnd)) {
            continue;
        }
        const std::size_t keywordSize = static_cast<std::size_t>(keywordEnd - keyword);
        const auto is = [&](const char* word) {
            return std::strlen(word) == keywordSize && std::memcmp(keyword, word, keywordSize) == 0;
        };
        const char* token = nullptr;
        const char* tokenEnd = nullptr;
        if (is("f")) {
            std::uint64_t corners = 0;
            while (tokens.next(token, tokenEnd) && token[0] != '#') {
                ++corners;
                if (mayBeOutOfIntRange(token, tokenEnd)) {
                    checkFaceIndexRange(std::string(token, tokenEnd), sourceName, lineNumber,
                                        static_cast<std::size_t>(token - lineStart) + 1);
                }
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
        if (is("mtllib")) {
            if (!scan.firstMtllib) {
                std::string name = tokens.rest();
                while (!name.empty() && isSpace(name.back())) {
                    name.pop_back();
                }
                scan.firstMtllib = name;
            }
            continue;
        }
        const int kind = is("v") ? 0 : is("vn") ? 1 : is("vt") ? 2 : -1;
        if (kind < 0) {
            continue;
        }
        ++counts[kind];
        glm::vec3 position(0.0f);
        int coordinate = 0;
        while (tokens.next(token, tokenEnd) && token[0] != '#') {
            const std::optional<double> value = finiteNumber(token, tokenEnd);
            if (!value) {
                throw inputError(sourceName, "line " + std::to_string(lineNumber),
                                 std::string(names[kind]) + " " + std::to_string(counts[kind]) + ": " +
                                     quotedText(std::string(token, tokenEnd)) + " is not a finite number");
            }
            if (coordinate < 3) {
                position[coordinate++] = static_cast<float>(*value);
            }
        }
        if (kind == 0) {
            scan.positions.grow(position);
        }
    }
    return scan;
}

// The first MTL an OBJ names (mtllib), whose folder its texture names are relative to, as a path
// beside `objPath`; "" if none.
std::string mtlPathOf(const ObjScan& scan, const std::string& objPath) {
    if (!scan.firstMtllib) {
        return "";
    }
    std::string name = *scan.firstMtllib;
    std::replace(name.begin(), name.end(), '\\', '/');
    return (fs::path(objPath).parent_path() / fs::path(name)).lexically_normal().string();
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

// tinyobjloader's hook for the files of mtllib lines, served from an MtlSource. It records what it
// was asked and answered, so that the same materials can be made again from the record alone
// (addObjMaterials).
class MtlSourceReader : public tinyobj::MaterialReader {
public:
    explicit MtlSourceReader(const MtlSource& source) : source_(source) {}

    const std::vector<MtlLookup>& lookups() const { return lookups_; }

    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* materialMap, std::string* warning, std::string* error) override {
        std::string problem;
        std::optional<std::string> text = source_(name, problem);
        if (!text) {
            *warning += "material file " + quotedText(name) + " " + problem + "\n";
            lookups_.push_back({name, std::nullopt});
            return false;
        }
        std::istringstream in(*text);
        tinyobj::LoadMtl(materialMap, materials, &in, warning, error);
        lookups_.push_back({name, std::move(text)});
        return true;
    }

private:
    const MtlSource& source_;
    std::vector<MtlLookup> lookups_;
};

// The materials of `lookups`' MTL texts as tinyobjloader read them, in order, with those that state
// a transmission filter (Tf, or its older name Kt), which tinyobjloader cannot tell from an absent one.
struct MtlMaterials {
    std::vector<tinyobj::material_t> materials;
    std::set<std::string> withTransmissionFilter;
};

MtlMaterials readMtlMaterials(const std::vector<MtlLookup>& lookups) {
    MtlMaterials result;
    std::map<std::string, int> materialMap;
    std::string warning;  // given when the OBJ was first read
    std::string error;
    for (const MtlLookup& lookup : lookups) {
        if (lookup.text) {
            std::istringstream in(*lookup.text);
            tinyobj::LoadMtl(&materialMap, &result.materials, &in, &warning, &error);
            findTransmissionFilters(*lookup.text, result.withTransmissionFilter);
        }
    }
    return result;
}

// Adds the MTL's materials to `scene` (named "<obj file name>/<material name>") and requests their
// image maps; returns the scene index of each.
std::vector<int> addMaterials(const MtlMaterials& mtl, const std::string& objPath, const std::string& mtlPath,
                              const ObjOptions& options, Scene& scene, Warnings& warnings) {
    std::vector<int> sceneMaterials;
    const std::string fileName = fs::path(objPath).filename().string();
    const std::string folder = fs::path(mtlPath).parent_path().string();
    for (const tinyobj::material_t& material : mtl.materials) {
        Material made = materialFromMtl(material, fileName + "/" + material.name,
                                        mtl.withTransmissionFilter.count(material.name) > 0);
        made.normalConvention = options.normalConvention;
        const int index = scene.addMaterial(std::move(made));
        sceneMaterials.push_back(index);
        if (options.textureRequests != nullptr) {
            requestMaps(material, index, folder, mtlPath, *options.textureRequests, warnings);
        }
    }
    return sceneMaterials;
}

// The text as a stream, without the copy of it that an istringstream makes.
class TextStreamBuffer : public std::streambuf {
public:
    explicit TextStreamBuffer(const std::string& text) {
        char* begin = const_cast<char*>(text.data());  // the get area is only read
        setg(begin, begin, begin + text.size());
    }
};

// The vertices of the indexed mesh: the distinct (position, normal, uv) index triples of the faces'
// corners, numbered in the order the faces first name them. The vertices of one position form a
// list (mostly of one), so a lookup is a walk of that list rather than a hash.
class VertexTable {
public:
    explicit VertexTable(std::size_t positionCount) : firstOfPosition_(positionCount, none) {}

    std::uint32_t vertexOf(const VertexKey& key) {
        for (std::uint32_t v = firstOfPosition_[static_cast<std::size_t>(key.position)]; v != none; v = next_[v]) {
            if (keys_[v].normal == key.normal && keys_[v].uv == key.uv) {
                return v;
            }
        }
        const auto v = static_cast<std::uint32_t>(keys_.size());
        keys_.push_back(key);
        next_.push_back(firstOfPosition_[static_cast<std::size_t>(key.position)]);
        firstOfPosition_[static_cast<std::size_t>(key.position)] = v;
        return v;
    }
    // The key of each vertex, in vertex order.
    const std::vector<VertexKey>& keys() const { return keys_; }

private:
    static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> firstOfPosition_;
    std::vector<std::uint32_t> next_;  // the next vertex of the same position
    std::vector<VertexKey> keys_;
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
    const std::size_t warningsBefore = warnings.size();
    const ObjScan scan = prescan(text, path, warnings);
    const std::uint64_t total = options.trianglesBefore + scan.triangles;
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
    TextStreamBuffer buffer(text);
    std::istream in(&buffer);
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

    // Materials: the MTL's, unless the scene names one for the whole mesh. They are made from the
    // record of the MTL files read, as addObjMaterials makes them for a mesh from the cache.
    ObjMaterialFiles materialFiles{mtlReader.lookups(), mtlPathOf(scan, sourceName)};
    const Warnings textWarnings(warnings.begin() + static_cast<std::ptrdiff_t>(warningsBefore), warnings.end());
    std::vector<int> sceneMaterial;
    if (options.materialOverride < 0) {
        sceneMaterial = addObjMaterials(materialFiles, sourceName, options, scene, warnings);
    }
    if (options.details != nullptr) {
        *options.details = ObjLoadDetails{std::move(materialFiles), sceneMaterial, textWarnings, scan.positions};
    }

    Mesh mesh;
    mesh.triangles.reserve(scan.triangles);
    mesh.materials.reserve(scan.triangles);
    VertexTable vertices(static_cast<std::size_t>(positionCount));
    bool anyFileNormal = false;
    std::vector<std::uint32_t> polygon;
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (std::size_t face = 0; face < shape.mesh.num_face_vertices.size(); ++face) {
            const std::size_t corners = shape.mesh.num_face_vertices[face];
            const auto where = [&] { return "object " + quotedText(shape.name) + ", face " + std::to_string(face + 1); };
            polygon.resize(corners);
            for (std::size_t c = 0; c < corners; ++c) {
                const tinyobj::index_t& index = shape.mesh.indices[offset + c];
                if (index.vertex_index < 0) {
                    // tinyobjloader has already turned a relative index (-k: the k-th vertex back) into
                    // an absolute one; below zero it reached before the first vertex.
                    throw inputError(path, where(), "a relative vertex index is out of range: it reaches " +
                                                        std::to_string(-index.vertex_index) +
                                                        " before the first vertex (the file has " +
                                                        std::to_string(positionCount) + " vertices)");
                }
                if (index.vertex_index >= positionCount) {
                    throw inputError(path, where(), "vertex index " + std::to_string(index.vertex_index + 1) +
                                                        " is out of range (the file has " + std::to_string(positionCount) +
                                                        " vertices)");
                }
                if (index.normal_index >= normalCount || index.normal_index < -1) {
                    throw inputError(path, where(), "normal index " + std::to_string(index.normal_index + 1) +
                                                        " is out of range (the file has " + std::to_string(normalCount) +
                                                        " normals)");
                }
                if (index.texcoord_index >= uvCount || index.texcoord_index < -1) {
                    throw inputError(path, where(), "texture coordinate index " + std::to_string(index.texcoord_index + 1) +
                                                        " is out of range (the file has " + std::to_string(uvCount) +
                                                        " texture coordinates)");
                }
                anyFileNormal = anyFileNormal || index.normal_index >= 0;
                polygon[c] = vertices.vertexOf({index.vertex_index, index.normal_index, index.texcoord_index});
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
    const std::vector<VertexKey>& keys = vertices.keys();
    mesh.positions.reserve(keys.size());
    for (const VertexKey& k : keys) {
        mesh.positions.push_back(toVec3(&attrib.vertices[3 * static_cast<std::size_t>(k.position)]));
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
                byPosition.push_back({static_cast<std::uint32_t>(keys[t[0]].position),
                                      static_cast<std::uint32_t>(keys[t[1]].position),
                                      static_cast<std::uint32_t>(keys[t[2]].position)});
            }
            smoothByPosition = angleWeightedNormals(filePositions, byPosition);
        }
        mesh.normals.reserve(keys.size());
        for (const VertexKey& k : keys) {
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

std::vector<int> addObjMaterials(const ObjMaterialFiles& files, const std::string& objPath, const ObjOptions& options,
                                 Scene& scene, Warnings& warnings) {
    return addMaterials(readMtlMaterials(files.lookups), objPath, files.mtlPath, options, scene, warnings);
}

}  // namespace tessera
