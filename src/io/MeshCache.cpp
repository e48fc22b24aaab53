#include "tessera/io/MeshCache.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/HugePages.hpp"
#include "tessera/io/AtomicFile.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace tessera {

namespace fs = std::filesystem;

namespace {

// The file's first eight bytes after the header's length, and the version of what follows: bump
// formatVersion whenever the order or meaning of the fields below changes.
constexpr std::uint64_t magic = 0x31485345'4d525354ull;  // "TSRMESH1" in a little-endian file
constexpr std::uint32_t formatVersion = 3;

// The geometry's layout as this build has it: an entry written with another is not read.
struct Layout {
    std::uint32_t soupLayout = TriangleSoup::layoutVersion;
    std::uint32_t narrowNode = sizeof(WideTree<4>::Node);
    std::uint32_t wideNode = sizeof(WideTree<8>::Node);
    std::uint32_t corner = sizeof(float);
    std::uint32_t shadingRecord = sizeof(TriangleSoup::ShadingRecord);
    std::uint32_t box = sizeof(AABB);

    bool operator==(const Layout& other) const { return std::memcmp(this, &other, sizeof(Layout)) == 0; }
};
static_assert(std::has_unique_object_representations_v<Layout>, "compared byte for byte");

// The fields of an entry's header, appended as the bytes of this machine (an entry is read by the
// build that wrote it or one of the same layout, never carried to another machine's byte order:
// the magic number would not match).
class HeaderWriter {
public:
    template <class T>
    void put(const T& value) {
        static_assert(std::is_trivially_copyable_v<T>, "written as its bytes");
        bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
    }
    void put(const std::string& text) {
        put(static_cast<std::uint64_t>(text.size()));
        bytes_ += text;
    }
    const std::string& bytes() const { return bytes_; }

private:
    std::string bytes_;
};

// Reads what HeaderWriter wrote; every read checks that the bytes are there, so a damaged header
// gives false, never a read past its end.
class HeaderReader {
public:
    explicit HeaderReader(const std::string& bytes) : bytes_(bytes) {}
    template <class T>
    bool get(T& value) {
        static_assert(std::is_trivially_copyable_v<T>, "read as its bytes");
        if (bytes_.size() - at_ < sizeof(T)) {
            return false;
        }
        std::memcpy(&value, bytes_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return true;
    }
    bool get(std::string& text) {
        std::uint64_t size = 0;
        if (!get(size) || bytes_.size() - at_ < size) {
            return false;
        }
        text.assign(bytes_, at_, static_cast<std::size_t>(size));
        at_ += static_cast<std::size_t>(size);
        return true;
    }
    bool atEnd() const { return at_ == bytes_.size(); }

private:
    const std::string& bytes_;
    std::size_t at_ = 0;
};

// The element counts of an entry's arrays, in the order they follow the header, with the few
// values of the wide trees that are not arrays.
struct ArrayCounts {
    std::uint64_t shading = 0;
    std::uint64_t normals = 0;
    std::uint64_t uvs = 0;
    std::uint64_t narrowNodes = 0;
    std::uint64_t narrowCorners = 0;
    std::uint64_t narrowLeafFirst = 0;
    std::uint64_t wideNodes = 0;
    std::uint64_t wideCorners = 0;
    std::uint64_t wideLeafFirst = 0;
};

template <int W>
struct WideTreeValues {
    AABB bounds;
    std::uint32_t rootReference = 0;
    std::uint32_t rootCount = 0;
};

// The key as the header holds it: the OBJ file's identity, the box around its positions, then
// the options.
void putKey(HeaderWriter& out, const MeshCacheKey& key, const AABB& positionBounds) {
    out.put(key.objPath);
    out.put(key.objBytes);
    out.put(key.objContentHash);
    out.put(positionBounds);
    out.put(static_cast<std::uint8_t>(key.smooth));
    out.put(static_cast<std::uint8_t>(key.materialOverride));
    out.put(static_cast<std::int32_t>(key.tree.maxLeafSize));
    out.put(static_cast<std::uint8_t>(key.tree.builder));
    out.put(static_cast<std::uint8_t>(key.tree.isa));
    out.put(key.renderOrigin);
}

// Reads the header's start (magic, version, layout) and the OBJ file's identity: why it is not
// that of `key`'s entry, or "" when it is. `positionBounds` gets the box.
std::string identityMismatch(HeaderReader& in, const MeshCacheKey& key, AABB& positionBounds) {
    std::uint64_t readMagic = 0;
    std::uint32_t readVersion = 0;
    Layout layout;  // this build's, until the entry's is read over it
    if (!in.get(readMagic) || readMagic != magic) {
        return "is not a tessera mesh cache entry";
    }
    if (!in.get(readVersion) || readVersion != formatVersion || !in.get(layout) || !(layout == Layout{})) {
        return "was written by another version of tessera";
    }
    std::string path;
    std::uint64_t bytes = 0;
    std::uint64_t contentHash = 0;
    if (!(in.get(path) && in.get(bytes) && in.get(contentHash) && in.get(positionBounds))) {
        return "is damaged (its header is cut short)";
    }
    if (path != key.objPath) {
        return "holds the mesh of another OBJ file";  // whose entry name is the same
    }
    if (bytes != key.objBytes || contentHash != key.objContentHash) {
        return "is out of date (the OBJ file's content has changed since)";
    }
    return "";
}

// Reads the options of the header: why they are not `key`'s, or "" when they are.
std::string optionsMismatch(HeaderReader& in, const MeshCacheKey& key) {
    std::uint8_t smooth = 0;
    std::uint8_t materialOverride = 0;
    std::int32_t leafSize = 0;
    std::uint8_t builder = 0;
    std::uint8_t isa = 0;
    glm::dvec3 renderOrigin(0.0);
    if (!(in.get(smooth) && in.get(materialOverride) && in.get(leafSize) && in.get(builder) && in.get(isa) &&
          in.get(renderOrigin))) {
        return "is damaged (its header is cut short)";
    }
    if (smooth != key.smooth || materialOverride != key.materialOverride || leafSize != key.tree.maxLeafSize ||
        builder != static_cast<std::uint8_t>(key.tree.builder) || isa != static_cast<std::uint8_t>(key.tree.isa)) {
        return "holds the mesh for other options";  // whose entry name is the same
    }
    if (renderOrigin != key.renderOrigin) {
        return "holds the mesh as seen from another eye (its positions are relative to it)";
    }
    return "";
}

// A file read through its descriptor (an entry, or the OBJ file that keyOf hashes): exactly the
// bytes asked for, or false.
class ReadableFile {
public:
    explicit ReadableFile(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)) {}
    ~ReadableFile() {
        if (fd_ >= 0) {
            ::close(fd_);
        }
    }
    ReadableFile(const ReadableFile&) = delete;
    ReadableFile& operator=(const ReadableFile&) = delete;

    bool opened() const { return fd_ >= 0; }
    // The size of a regular file, or nullopt for anything else.
    std::optional<std::uint64_t> regularSize() const {
        struct stat status {};
        if (::fstat(fd_, &status) != 0 || !S_ISREG(status.st_mode)) {
            return std::nullopt;
        }
        return static_cast<std::uint64_t>(status.st_size);
    }
    bool read(void* data, std::size_t size) {
        auto* bytes = static_cast<char*>(data);
        std::size_t done = 0;
        while (done < size) {
            const ssize_t got = ::read(fd_, bytes + done, size - done);
            if (got < 0 && errno == EINTR) {
                continue;
            }
            if (got <= 0) {
                return false;
            }
            done += static_cast<std::size_t>(got);
        }
        return true;
    }

private:
    int fd_;
};

// An entry is its header's length, the header, the header's checksum, the arrays and the checksum
// of all before it (8-byte numbers each but the header and arrays).
constexpr std::uint64_t framingBytes = 3 * sizeof(std::uint64_t);

// Reads the header of an entry of `fileBytes` and checks it against its own checksum, so that
// nothing of a damaged header is used (not even the box a preview frames); "" and `header` filled,
// or why not.
std::string readHeader(ReadableFile& file, std::uint64_t fileBytes, std::string& header) {
    std::uint64_t headerBytes = 0;
    if (fileBytes < framingBytes || !file.read(&headerBytes, sizeof headerBytes) ||
        headerBytes > fileBytes - framingBytes) {
        return "is damaged (cut short)";
    }
    header.assign(static_cast<std::size_t>(headerBytes), '\0');
    std::uint64_t headerSum = 0;
    if (!file.read(header.data(), header.size()) || !file.read(&headerSum, sizeof headerSum)) {
        return "is damaged (cut short)";
    }
    if (headerSum != checksum(header.data(), header.size(), headerBytes)) {
        return "is damaged (its header's checksum does not match)";
    }
    return "";
}

// Reads `count` elements into the empty `array` and folds their checksum into `sum`.
template <class Array>
bool readArray(ReadableFile& file, std::uint64_t count, Array& array, std::uint64_t& sum) {
    // Filling a fresh array touches each of its pages first, and on a virtual machine each page
    // fault is slow: 4 KiB pages made most of a large entry's reading time (docs/performance.md,
    // "Loading meshes"), huge pages make it one fault per 2 MiB.
    reserveOnHugePages(array, static_cast<std::size_t>(count));
    array.resize(static_cast<std::size_t>(count));
    const std::size_t bytes = array.size() * sizeof(typename Array::value_type);
    if (!file.read(array.data(), bytes)) {
        return false;
    }
    sum = checksum(array.data(), bytes, sum);
    return true;
}

template <class Array>
ByteSpan spanOf(const Array& array) {
    return {array.data(), array.size() * sizeof(typename Array::value_type)};
}

std::string fileNameOf(const std::string& path) {
    return fs::path(path).filename().string();
}

}  // namespace

std::uint64_t checksum(const void* data, std::size_t size, std::uint64_t seed) {
    return XXH3_64bits_withSeed(data, size, seed);
}

void MeshCacheKey::setContent(const std::string& objText) {
    objBytes = objText.size();
    objContentHash = checksum(objText.data(), objText.size());
}

std::optional<MeshCacheKey> MeshCache::keyOf(const std::string& objPath, const ObjOptions& options,
                                             const TreeSettings& tree, const glm::dvec3& renderOrigin) {
    ReadableFile file(objPath);
    const std::optional<std::uint64_t> fileBytes = file.opened() ? file.regularSize() : std::nullopt;
    if (!fileBytes) {
        return std::nullopt;
    }
    // XXH3's streaming state gives what checksum() of the whole file would (xxhash.h), here a
    // piece the size of a core's L2 cache at a time.
    const std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> state(XXH3_createState(), XXH3_freeState);
    if (!state || XXH3_64bits_reset_withSeed(state.get(), 0) != XXH_OK) {
        return std::nullopt;
    }
    std::vector<char> piece(static_cast<std::size_t>(std::min<std::uint64_t>(*fileBytes, 256 * 1024)));
    for (std::uint64_t left = *fileBytes; left > 0;) {
        const auto bytes = static_cast<std::size_t>(std::min<std::uint64_t>(left, piece.size()));
        if (!file.read(piece.data(), bytes) || XXH3_64bits_update(state.get(), piece.data(), bytes) != XXH_OK) {
            return std::nullopt;
        }
        left -= bytes;
    }
    MeshCacheKey key;
    std::error_code error;
    const fs::path canonical = fs::canonical(objPath, error);
    key.objPath = error ? fs::absolute(objPath).lexically_normal().string() : canonical.string();
    key.objBytes = *fileBytes;
    key.objContentHash = XXH3_64bits_digest(state.get());
    key.smooth = options.smooth;
    key.materialOverride = options.materialOverride >= 0;
    key.tree = tree;
    key.renderOrigin = renderOrigin;
    return key;
}

std::string MeshCache::entryPath(const MeshCacheKey& key) const {
    HeaderWriter name;
    name.put(key.objPath);
    name.put(static_cast<std::uint8_t>(key.smooth));
    name.put(static_cast<std::uint8_t>(key.materialOverride));
    name.put(static_cast<std::int32_t>(key.tree.maxLeafSize));
    name.put(static_cast<std::uint8_t>(key.tree.builder));
    name.put(static_cast<std::uint8_t>(key.tree.isa));
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx",
                  static_cast<unsigned long long>(checksum(name.bytes().data(), name.bytes().size())));
    const std::string stem = fs::path(key.objPath).stem().string().substr(0, 64);
    return (fs::path(folder_) / (stem + "-" + hash + ".mesh")).string();
}

std::optional<AABB> MeshCache::positionBounds(const MeshCacheKey& key) const {
    if (!enabled()) {
        return std::nullopt;
    }
    ReadableFile file(entryPath(key));
    const std::optional<std::uint64_t> fileBytes = file.opened() ? file.regularSize() : std::nullopt;
    std::string header;
    if (!fileBytes || !readHeader(file, *fileBytes, header).empty()) {
        return std::nullopt;
    }
    HeaderReader in(header);
    AABB bounds;
    if (!identityMismatch(in, key, bounds).empty()) {
        return std::nullopt;
    }
    return bounds;
}

std::optional<CachedMesh> MeshCache::find(const MeshCacheKey& key, const MtlSource& mtlFiles,
                                          std::vector<std::string>& notes) const {
    if (!enabled()) {
        return std::nullopt;
    }
    const std::string path = entryPath(key);
    const std::string name = fileNameOf(key.objPath);
    const auto miss = [&](const std::string& why) -> std::optional<CachedMesh> {
        notes.push_back("mesh cache: " + quotedText(path) + " " + why + "; " + name +
                        " is loaded from the OBJ and cached anew");
        return std::nullopt;
    };
    ReadableFile file(path);
    if (!file.opened()) {
        notes.push_back("mesh cache: no entry for " + name + " yet (" + quotedText(path) + "); it is written once built");
        return std::nullopt;
    }
    const std::optional<std::uint64_t> fileBytes = file.regularSize();
    if (!fileBytes) {
        return miss("is not a regular file");
    }
    std::string header;
    if (std::string damage = readHeader(file, *fileBytes, header); !damage.empty()) {
        return miss(damage);
    }
    const std::uint64_t headerBytes = header.size();
    std::uint64_t sum = checksum(header.data(), header.size(), headerBytes);
    HeaderReader in(header);
    AABB positionBounds;
    if (std::string mismatch = identityMismatch(in, key, positionBounds); !mismatch.empty()) {
        return miss(mismatch);
    }
    if (std::string mismatch = optionsMismatch(in, key); !mismatch.empty()) {
        return miss(mismatch);
    }
    CachedMesh mesh;
    std::uint32_t lookups = 0;
    if (!in.get(lookups)) {
        return miss("is damaged (its header is cut short)");
    }
    for (std::uint32_t i = 0; i < lookups; ++i) {
        MtlLookup lookup;
        std::uint8_t hasText = 0;
        std::string text;
        if (!in.get(lookup.name) || !in.get(hasText) || !in.get(text)) {
            return miss("is damaged (its header is cut short)");
        }
        if (hasText != 0) {
            lookup.text = std::move(text);
        }
        std::string problem;
        const std::optional<std::string> now = mtlFiles(lookup.name, problem);
        if (now != lookup.text) {
            return miss("is out of date (material file '" + lookup.name + "' has changed)");
        }
        mesh.materialFiles.lookups.push_back(std::move(lookup));
    }
    std::uint32_t warnings = 0;
    if (!in.get(mesh.materialFiles.mtlPath) || !in.get(warnings)) {
        return miss("is damaged (its header is cut short)");
    }
    for (std::uint32_t i = 0; i < warnings; ++i) {
        Warning warning;
        if (!in.get(warning.kind) || !in.get(warning.example) || !in.get(warning.text)) {
            return miss("is damaged (its header is cut short)");
        }
        mesh.textWarnings.push_back(std::move(warning));
    }
    std::uint32_t materialCount = 0;
    ArrayCounts counts;
    WideTreeValues<4> narrow;
    WideTreeValues<8> wide;
    if (!in.get(materialCount) || !in.get(counts) || !in.get(narrow) || !in.get(wide) || !in.atEnd()) {
        return miss("is damaged (its header does not hold what it should)");
    }
    // The arrays must fill the rest of the file exactly (less the checksum) before any is made.
    const std::uint64_t rest = *fileBytes - framingBytes - headerBytes;
    std::uint64_t needed = 0;
    const auto add = [&](std::uint64_t count, std::size_t elementBytes) {
        if (count > rest / elementBytes) {
            needed = rest + 1;
        } else {
            needed += count * elementBytes;
        }
    };
    add(counts.shading, sizeof(TriangleSoup::ShadingRecord));
    add(counts.normals, sizeof(glm::vec3));
    add(counts.uvs, sizeof(glm::vec2));
    add(counts.narrowNodes, sizeof(WideTree<4>::Node));
    add(counts.narrowCorners, sizeof(float));
    add(counts.narrowLeafFirst, sizeof(std::uint32_t));
    add(counts.wideNodes, sizeof(WideTree<8>::Node));
    add(counts.wideCorners, sizeof(float));
    add(counts.wideLeafFirst, sizeof(std::uint32_t));
    if (needed != rest) {
        return miss("is damaged (its size does not match its header: cut short or overwritten)");
    }
    TriangleSoup::Parts& parts = mesh.parts;
    WideTree<4>::NodeArray narrowNodes;
    WideTree<8>::NodeArray wideNodes;
    std::uint64_t storedSum = 0;
    if (!(readArray(file, counts.shading, parts.shading, sum) &&
          readArray(file, counts.normals, parts.vertexNormals, sum) && readArray(file, counts.uvs, parts.vertexUvs, sum) &&
          readArray(file, counts.narrowNodes, narrowNodes, sum) &&
          readArray(file, counts.narrowCorners, parts.narrow.corners, sum) &&
          readArray(file, counts.narrowLeafFirst, parts.narrow.leafFirstTriangle, sum) &&
          readArray(file, counts.wideNodes, wideNodes, sum) && readArray(file, counts.wideCorners, parts.wide.corners, sum) &&
          readArray(file, counts.wideLeafFirst, parts.wide.leafFirstTriangle, sum) &&
          file.read(&storedSum, sizeof storedSum))) {
        return miss("is damaged (cut short)");
    }
    if (storedSum != sum) {
        return miss("is damaged (its checksum does not match its content)");
    }
    // What the soup indexes outside its tree: the triangles' vertices and materials.
    const std::size_t vertexLimit = std::max(parts.vertexNormals.size(), parts.vertexUvs.size());
    for (const TriangleSoup::ShadingRecord& record : parts.shading) {
        for (const std::uint32_t vertex : record.vertices) {
            if ((!parts.vertexNormals.empty() && vertex >= parts.vertexNormals.size()) ||
                (!parts.vertexUvs.empty() && vertex >= parts.vertexUvs.size())) {
                return miss("is damaged (a triangle names a vertex beyond " + std::to_string(vertexLimit) + ")");
            }
        }
        if (record.material < -1 || record.material >= static_cast<int>(materialCount)) {
            return miss("is damaged (a triangle names a material the OBJ does not have)");
        }
    }
    parts.isa = key.tree.isa;
    parts.narrow.tree = WideTree<4>(std::move(narrowNodes), narrow.bounds, narrow.rootReference, narrow.rootCount);
    parts.wide.tree = WideTree<8>(std::move(wideNodes), wide.bounds, wide.rootReference, wide.rootCount);
    // The tree of the entry's kernel must walk inside its arrays (the soup checks this again).
    try {
        if (treeWidth(parts.isa) == 8) {
            parts.wide.checkConsistency(parts.shading.size());
        } else {
            parts.narrow.checkConsistency(parts.shading.size());
        }
    } catch (const std::invalid_argument& error) {
        return miss(std::string("is damaged (") + error.what() + ")");
    }
    notes.push_back("mesh cache: read " + name + " (" + std::to_string(mesh.triangleCount()) + " triangles, " +
                    "its trees built) from " + quotedText(path));
    return mesh;
}

void MeshCache::store(const MeshCacheKey& key, const ObjLoadDetails& details, int defaultMaterial,
                      const TriangleSoup& soup, std::vector<std::string>& notes) const {
    if (!enabled()) {
        return;
    }
    const std::string path = entryPath(key);
    // The triangles' materials in the OBJ's own numbering: the scene's may differ next time.
    std::vector<int> localOf;  // by scene index
    for (std::size_t k = 0; k < details.sceneMaterials.size(); ++k) {
        const auto scene = static_cast<std::size_t>(details.sceneMaterials[k]);
        localOf.resize(std::max(localOf.size(), scene + 1), -1);
        localOf[scene] = static_cast<int>(k);
    }
    const TriangleSoup::Parts& parts = soup.parts();
    std::vector<TriangleSoup::ShadingRecord> shading(parts.shading.begin(), parts.shading.end());
    for (TriangleSoup::ShadingRecord& record : shading) {
        const auto scene = static_cast<std::size_t>(record.material);
        const int local = record.material >= 0 && scene < localOf.size() ? localOf[scene] : -1;
        if (local < 0 && record.material != defaultMaterial) {
            notes.push_back("mesh cache: " + fileNameOf(key.objPath) + " is not cached: a triangle's material is "
                            "neither the default nor one of its MTL's");
            return;
        }
        record.material = local;
    }
    HeaderWriter out;
    out.put(magic);
    out.put(formatVersion);
    out.put(Layout{});
    putKey(out, key, details.positionBounds);
    out.put(static_cast<std::uint32_t>(details.materialFiles.lookups.size()));
    for (const MtlLookup& lookup : details.materialFiles.lookups) {
        out.put(lookup.name);
        out.put(static_cast<std::uint8_t>(lookup.text.has_value()));
        out.put(lookup.text.value_or(""));
    }
    out.put(details.materialFiles.mtlPath);
    out.put(static_cast<std::uint32_t>(details.textWarnings.size()));
    for (const Warning& warning : details.textWarnings) {
        out.put(warning.kind);
        out.put(warning.example);
        out.put(warning.text);
    }
    const BlockedTriangles<4>& narrow = parts.narrow;
    const BlockedTriangles<8>& wide = parts.wide;
    ArrayCounts counts;
    counts.shading = shading.size();
    counts.normals = parts.vertexNormals.size();
    counts.uvs = parts.vertexUvs.size();
    counts.narrowNodes = narrow.tree.nodes().size();
    counts.narrowCorners = narrow.corners.size();
    counts.narrowLeafFirst = narrow.leafFirstTriangle.size();
    counts.wideNodes = wide.tree.nodes().size();
    counts.wideCorners = wide.corners.size();
    counts.wideLeafFirst = wide.leafFirstTriangle.size();
    out.put(static_cast<std::uint32_t>(details.sceneMaterials.size()));
    out.put(counts);
    out.put(WideTreeValues<4>{narrow.tree.bounds(), narrow.tree.rootReference(), narrow.tree.rootCount()});
    out.put(WideTreeValues<8>{wide.tree.bounds(), wide.tree.rootReference(), wide.tree.rootCount()});

    const std::uint64_t headerBytes = out.bytes().size();
    const std::vector<ByteSpan> arrays = {
        spanOf(shading),          spanOf(parts.vertexNormals), spanOf(parts.vertexUvs),
        spanOf(narrow.tree.nodes()), spanOf(narrow.corners),     spanOf(narrow.leafFirstTriangle),
        spanOf(wide.tree.nodes()),   spanOf(wide.corners),       spanOf(wide.leafFirstTriangle),
    };
    const std::uint64_t headerSum = checksum(out.bytes().data(), out.bytes().size(), headerBytes);
    std::uint64_t sum = headerSum;
    std::uint64_t bytes = framingBytes + headerBytes;
    for (const ByteSpan& array : arrays) {
        sum = checksum(array.data, array.size, sum);
        bytes += array.size;
    }
    std::vector<ByteSpan> pieces = {{&headerBytes, sizeof headerBytes},
                                    {out.bytes().data(), out.bytes().size()},
                                    {&headerSum, sizeof headerSum}};
    pieces.insert(pieces.end(), arrays.begin(), arrays.end());
    pieces.push_back({&sum, sizeof sum});
    try {
        std::error_code error;
        fs::create_directories(folder_, error);
        if (error) {
            throw Error(ExitCode::failure, "cannot make the folder " + quotedText(folder_) + ": " + error.message());
        }
        PendingFile(pieces, path).commit();
        char size[32];
        std::snprintf(size, sizeof size, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
        notes.push_back("mesh cache: wrote " + fileNameOf(key.objPath) + " to " + quotedText(path) + " (" + size + ")");
    } catch (const Error& error) {
        notes.push_back("mesh cache: " + fileNameOf(key.objPath) + " is not cached: " + error.what());
    }
}

std::unique_ptr<TriangleSoup> CachedMesh::makeSoup(const std::vector<int>& sceneMaterials, int defaultMaterial,
                                                   bool cullBackfaces, TriangleTest test) {
    for (TriangleSoup::ShadingRecord& record : parts.shading) {
        const auto k = static_cast<std::size_t>(record.material);
        record.material = record.material >= 0 && k < sceneMaterials.size() ? sceneMaterials[k] : defaultMaterial;
    }
    return std::make_unique<TriangleSoup>(std::move(parts), cullBackfaces, test);
}

}  // namespace tessera
