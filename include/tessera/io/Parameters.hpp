#pragma once

#include "tessera/core/Error.hpp"
#include "tessera/core/RenderSpace.hpp"
#include "tessera/scene/RenderSettings.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tessera {

// The interval a number must lie in, by name: Range::positive() is (0, inf), Range::closed(0, 1)
// is [0, 1]. Messages print it as the scene format writes it: "must be in (0, inf), got -1".
struct Range {
    float low;
    float high;
    bool openLow;
    bool openHigh;

    static Range positive();                         // (0, inf)
    static Range nonNegative();                      // [0, inf)
    static Range closed(float low, float high);      // [low, high]
    static Range open(float low, float high);        // (low, high)
    static Range openClosed(float low, float high);  // (low, high]
    bool contains(float value) const;
    std::string describe() const;
};

// "null", "a boolean", "a number", "a string", "an array" or "an object", for messages.
std::string describeJson(const nlohmann::json& value);

// The keys of one JSON object of a scene file, read by name (as pbrt-v4's ParameterDictionary and
// Mitsuba's Properties are): each accessor checks the value's type and range and fails with an input
// error naming the file, the value's JSON pointer and the problem. Every key an accessor asks for,
// present or not, is a known key, so finish() can report the keys nobody asked for: the allowed keys
// of an object are the reads themselves.
//
// Contract: the JSON outlives the Parameters; call finish() once the object's reader has asked for
// everything it knows.
class Parameters {
public:
    // Fails unless `value` is an object. `path` is its JSON pointer ("" for the root).
    Parameters(const nlohmann::json& value, std::string path, std::string source);

    const std::string& path() const { return path_; }
    const std::string& source() const { return source_; }
    // The JSON pointer of `key` in this object, for messages: the key as readable() shows it.
    std::string at(const std::string& key) const { return path_ + "/" + readable(key); }
    [[noreturn]] void fail(const std::string& where, const std::string& what) const;

    // Whether the object has `key`; asks for it, so it is a known key either way.
    bool has(const char* key);
    // Fails with "missing key" unless the object has `key`. A present key that nobody asked for and
    // that is a near miss of `key` ("ey" for "eye") is reported instead, as finish() would.
    void require(const char* key);

    // The raw value of `key`, or nullptr; for values whose shape the reader checks itself.
    const nlohmann::json* value(const char* key);
    // The object under `key`, which must be there (an optional one: ask has() first).
    Parameters object(const char* key);

    // A number finite in single precision, within `range` where one is given.
    float number(const char* key, float fallback);
    float number(const char* key, float fallback, const Range& range);
    // A whole number in [low, high]; a float with no fractional part counts as one.
    long long integer(const char* key, long long fallback, long long low, long long high);
    // The same within a setting's range, which its flag shares (RenderSettings.hpp).
    long long integer(const char* key, long long fallback, const IntegerRange& range);
    bool boolean(const char* key, bool fallback);
    // A required string.
    std::string string(const char* key);
    // A required string that must be one of `names`; returns its index. Fails with
    // "unknown <what> 'x' (use 'a' or 'b')" and a "did you mean".
    std::size_t choice(const char* key, const std::string& what, const std::vector<std::string>& names);
    glm::vec3 vec3(const char* key, const glm::vec3& fallback);
    // A position [x, y, z] in the file's world space (or an object's own space: pass RenderSpace{}),
    // returned in render space; fails where it cannot be represented there in single precision.
    glm::vec3 position(const char* key, const glm::dvec3& fallback, const RenderSpace& space);
    // A color: [r, g, b] or one number for gray; every component >= 0.
    glm::vec3 color(const char* key, const glm::vec3& fallback);
    // One number for both components, or [a, b].
    glm::vec2 numberOrPair(const char* key, float fallback);
    // One number for all three components, or [x, y, z].
    glm::vec3 numberOrVec3(const char* key, float fallback);

    // Fails at the first key (in the object's order) that no accessor asked for, with a "did you
    // mean" among the keys that were asked for.
    void finish() const;

private:
    const nlohmann::json& json_;
    std::string path_;
    std::string source_;
    std::vector<std::string> asked_;  // in the order the reader asked

    void ask(const char* key);
};

// Checks of single JSON values, for values that are not under a key of an object (array elements).
// Each fails with an input error naming `source` and `where`.
float finiteFloat(const nlohmann::json& value, const std::string& where, const std::string& source);
double finiteDouble(const nlohmann::json& value, const std::string& where, const std::string& source);
glm::vec3 vec3Value(const nlohmann::json& value, const std::string& where, const std::string& source);
glm::dvec3 dvec3Value(const nlohmann::json& value, const std::string& where, const std::string& source);

}  // namespace tessera
