#include "tessera/io/Parameters.hpp"

#include "tessera/core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tessera {

using nlohmann::json;

Range Range::positive() {
    return {0.0f, std::numeric_limits<float>::infinity(), true, true};
}

Range Range::nonNegative() {
    return {0.0f, std::numeric_limits<float>::infinity(), false, true};
}

Range Range::closed(float low, float high) {
    return {low, high, false, false};
}

Range Range::open(float low, float high) {
    return {low, high, true, true};
}

Range Range::openClosed(float low, float high) {
    return {low, high, true, false};
}

bool Range::contains(float value) const {
    const bool aboveLow = openLow ? value > low : value >= low;
    const bool belowHigh = openHigh ? value < high : value <= high;
    return aboveLow && belowHigh;
}

std::string Range::describe() const {
    std::ostringstream range;
    range << (openLow ? "(" : "[") << low << ", ";
    if (std::isinf(high)) {
        range << "inf)";
    } else {
        range << high << (openHigh ? ")" : "]");
    }
    return range.str();
}

std::string describeJson(const json& value) {
    switch (value.type()) {
        case json::value_t::null: return "null";
        case json::value_t::boolean: return "a boolean";
        case json::value_t::string: return "a string";
        case json::value_t::array: return "an array";
        case json::value_t::object: return "an object";
        default: return "a number";
    }
}

float finiteFloat(const json& value, const std::string& where, const std::string& source) {
    if (!value.is_number()) {
        throw inputError(source, where, "expected a number, got " + describeJson(value));
    }
    const double number = value.get<double>();
    if (!std::isfinite(number) || std::fabs(number) > static_cast<double>(std::numeric_limits<float>::max())) {
        throw inputError(source, where, "number " + value.dump() + " is not finite in single precision");
    }
    return static_cast<float>(number);
}

// Finite and within float range, kept in double (for positions, which are translated into render
// space before they are rounded to float).
double finiteDouble(const json& value, const std::string& where, const std::string& source) {
    finiteFloat(value, where, source);
    return value.get<double>();
}

namespace {

void expectThree(const json& value, const std::string& where, const std::string& source) {
    if (!value.is_array() || value.size() != 3) {
        throw inputError(source, where,
                         "expected an array of 3 numbers, got " +
                             (value.is_array() ? "an array of " + std::to_string(value.size()) : describeJson(value)));
    }
}

}  // namespace

glm::vec3 vec3Value(const json& value, const std::string& where, const std::string& source) {
    expectThree(value, where, source);
    return {finiteFloat(value[0], where + "/0", source), finiteFloat(value[1], where + "/1", source),
            finiteFloat(value[2], where + "/2", source)};
}

glm::dvec3 dvec3Value(const json& value, const std::string& where, const std::string& source) {
    expectThree(value, where, source);
    return {finiteDouble(value[0], where + "/0", source), finiteDouble(value[1], where + "/1", source),
            finiteDouble(value[2], where + "/2", source)};
}

Parameters::Parameters(const json& value, std::string path, std::string source)
    : json_(value), path_(std::move(path)), source_(std::move(source)) {
    if (!json_.is_object()) {
        fail(path_.empty() ? "/" : path_, "expected an object, got " + describeJson(json_));
    }
}

void Parameters::fail(const std::string& where, const std::string& what) const {
    throw inputError(source_, where, what);
}

void Parameters::ask(const char* key) {
    if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) {
        asked_.emplace_back(key);
    }
}

bool Parameters::has(const char* key) {
    ask(key);
    return json_.contains(key);
}

void Parameters::require(const char* key) {
    if (has(key)) {
        return;
    }
    for (const auto& item : json_.items()) {
        const bool asked = std::find(asked_.begin(), asked_.end(), item.key()) != asked_.end();
        if (!asked && !suggestion(item.key(), {key}).empty()) {
            fail(at(item.key()), "unknown key " + quotedText(item.key()) + suggestion(item.key(), asked_));
        }
    }
    fail(path_.empty() ? "/" : path_, std::string("missing key '") + key + "'");
}

const json* Parameters::value(const char* key) {
    return has(key) ? &json_.at(key) : nullptr;
}

Parameters Parameters::object(const char* key) {
    require(key);
    return Parameters(json_.at(key), at(key), source_);
}

float Parameters::number(const char* key, float fallback) {
    return has(key) ? finiteFloat(json_.at(key), at(key), source_) : fallback;
}

float Parameters::number(const char* key, float fallback, const Range& range) {
    const float value = number(key, fallback);
    if (!range.contains(value)) {
        std::ostringstream got;
        got << value;
        fail(at(key), "must be in " + range.describe() + ", got " + got.str());
    }
    return value;
}

long long Parameters::integer(const char* key, long long fallback, long long low, long long high) {
    return integer(key, fallback, IntegerRange{low, high});
}

long long Parameters::integer(const char* key, long long fallback, const IntegerRange& range) {
    if (!has(key)) {
        return fallback;
    }
    const json& value = json_.at(key);
    const auto inRange = [&](long long number) {
        if (!range.contains(number)) {
            fail(at(key), range.refusal(std::to_string(number)));
        }
        return number;
    };
    if (!value.is_number_integer()) {
        if (value.is_number_float() && std::isfinite(value.get<double>()) &&
            value.get<double>() == std::floor(value.get<double>()) && std::fabs(value.get<double>()) < 9e15) {
            return inRange(static_cast<long long>(value.get<double>()));
        }
        fail(at(key), "expected an integer, got " + (value.is_number() ? value.dump() : describeJson(value)));
    }
    if (value.is_number_unsigned() && value.get<unsigned long long>() > static_cast<unsigned long long>(range.high)) {
        fail(at(key), range.refusal(value.dump()));
    }
    return inRange(value.get<long long>());
}

bool Parameters::boolean(const char* key, bool fallback) {
    if (!has(key)) {
        return fallback;
    }
    if (!json_.at(key).is_boolean()) {
        fail(at(key), "expected true or false, got " + describeJson(json_.at(key)));
    }
    return json_.at(key).get<bool>();
}

std::string Parameters::string(const char* key) {
    require(key);
    if (!json_.at(key).is_string()) {
        fail(at(key), "expected a string, got " + describeJson(json_.at(key)));
    }
    return json_.at(key).get<std::string>();
}

std::size_t Parameters::choice(const char* key, const std::string& what, const std::vector<std::string>& names) {
    const std::string name = string(key);
    const auto found = std::find(names.begin(), names.end(), name);
    if (found == names.end()) {
        std::string use;
        for (std::size_t i = 0; i < names.size(); ++i) {
            use += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + ("'" + names[i] + "'");
        }
        fail(at(key), "unknown " + what + " " + quotedText(name) + " (use " + use + ")" + suggestion(name, names));
    }
    return static_cast<std::size_t>(found - names.begin());
}

glm::vec3 Parameters::vec3(const char* key, const glm::vec3& fallback) {
    return has(key) ? vec3Value(json_.at(key), at(key), source_) : fallback;
}

glm::vec3 Parameters::position(const char* key, const glm::dvec3& fallback, const RenderSpace& space) {
    const glm::vec3 p = space.fromWorld(has(key) ? dvec3Value(json_.at(key), at(key), source_) : fallback);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        fail(at(key), "is too far from the camera's eye to be represented in single precision");
    }
    return p;
}

glm::vec3 Parameters::color(const char* key, const glm::vec3& fallback) {
    if (!has(key)) {
        return fallback;
    }
    const json& value = json_.at(key);
    const glm::vec3 c = value.is_number() ? glm::vec3(finiteFloat(value, at(key), source_))
                                          : vec3Value(value, at(key), source_);
    if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) {
        fail(at(key), "color components must be >= 0");
    }
    return c;
}

glm::vec2 Parameters::numberOrPair(const char* key, float fallback) {
    if (!has(key)) {
        return glm::vec2(fallback);
    }
    const json& v = json_.at(key);
    if (v.is_number()) {
        return glm::vec2(finiteFloat(v, at(key), source_));
    }
    if (!v.is_array() || v.size() != 2) {
        fail(at(key), "expected a number or an array of 2 numbers, got " + describeJson(v));
    }
    return {finiteFloat(v[0], at(key) + "/0", source_), finiteFloat(v[1], at(key) + "/1", source_)};
}

glm::vec3 Parameters::numberOrVec3(const char* key, float fallback) {
    if (!has(key)) {
        return glm::vec3(fallback);
    }
    const json& v = json_.at(key);
    return v.is_number() ? glm::vec3(finiteFloat(v, at(key), source_)) : vec3Value(v, at(key), source_);
}

void Parameters::finish() const {
    for (const auto& item : json_.items()) {
        if (std::find(asked_.begin(), asked_.end(), item.key()) == asked_.end()) {
            fail(at(item.key()), "unknown key " + quotedText(item.key()) + suggestion(item.key(), asked_));
        }
    }
}

}  // namespace tessera
