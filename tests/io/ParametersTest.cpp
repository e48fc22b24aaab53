// Parameters: the keys a reader asks for are the allowed keys; finish() reports the others with
// their JSON path and a "did you mean"; named ranges check numbers.
#include "tessera/core/Error.hpp"
#include "tessera/io/Parameters.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using namespace tessera;
using nlohmann::json;

template <class Read>
std::string errorOf(Read&& read) {
    try {
        read();
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "";
}

TEST(Parameters, FinishReportsTheFirstKeyNobodyAskedForWithASuggestion) {
    const json value = json::parse(R"({"radius": 2, "centre": [0, 0, 0]})");
    Parameters p(value, "/objects/0", "s.json");
    EXPECT_EQ(p.number("radius", 1.0f, Range::positive()), 2.0f);
    EXPECT_EQ(p.vec3("center", glm::vec3(0.0f)), glm::vec3(0.0f));  // absent, yet a known key
    EXPECT_EQ(errorOf([&] { p.finish(); }), "s.json: /objects/0/centre: unknown key 'centre' (did you mean 'center'?)");
}

TEST(Parameters, AKeyAskedForByHasIsKnownWhetherOrNotItIsThere) {
    const json value = json::parse(R"({"material": "m"})");
    Parameters p(value, "/objects/0", "s.json");
    EXPECT_TRUE(p.has("material"));
    EXPECT_FALSE(p.has("transform"));
    EXPECT_EQ(errorOf([&] { p.finish(); }), "");
}

TEST(Parameters, RangesAreNamedAndPrintedAsTheSceneFormatWritesThem) {
    const json value = json::parse(R"({"radius": -1, "fov": 180, "ior": 100, "shininess": 2e6})");
    Parameters p(value, "/x", "s.json");
    EXPECT_EQ(errorOf([&] { p.number("radius", 1.0f, Range::positive()); }), "s.json: /x/radius: must be in (0, inf), got -1");
    EXPECT_EQ(errorOf([&] { p.number("fov", 45.0f, Range::open(0.0f, 180.0f)); }),
              "s.json: /x/fov: must be in (0, 180), got 180");
    EXPECT_EQ(p.number("ior", 1.5f, Range::openClosed(0.0f, 100.0f)), 100.0f);
    EXPECT_EQ(errorOf([&] { p.number("shininess", 32.0f, Range::closed(0.0f, 1e6f)); }),
              "s.json: /x/shininess: must be in [0, 1e+06], got 2e+06");
    EXPECT_EQ(p.number("absent", 7.0f, Range::positive()), 7.0f);
}

TEST(Parameters, IntegersAcceptWholeFloatsAndNameTheirRange) {
    const json value = json::parse(R"({"a": 3.0, "b": 2.5, "c": 11, "d": 18446744073709551615})");
    Parameters p(value, "", "s.json");
    EXPECT_EQ(p.integer("a", 0, 0, 10), 3);
    EXPECT_EQ(errorOf([&] { p.integer("b", 0, 0, 10); }), "s.json: /b: expected an integer, got 2.5");
    EXPECT_EQ(errorOf([&] { p.integer("c", 0, 0, 10); }), "s.json: /c: must be in [0, 10], got 11");
    EXPECT_EQ(errorOf([&] { p.integer("d", 0, 0, 10); }), "s.json: /d: must be in [0, 10], got 18446744073709551615");
}

TEST(Parameters, AMissingRequiredKeyIsReportedAsTheMisspellingBesideIt) {
    const json misspelt = json::parse(R"({"ey": [0, 0, 0]})");
    Parameters p(misspelt, "/camera", "s.json");
    EXPECT_EQ(errorOf([&] { p.require("eye"); }), "s.json: /camera/ey: unknown key 'ey' (did you mean 'eye'?)");
    const json absent = json::parse(R"({"fov": 40})");
    Parameters q(absent, "/camera", "s.json");
    EXPECT_EQ(errorOf([&] { q.require("eye"); }), "s.json: /camera: missing key 'eye'");
    const json root = json::parse(R"({})");
    Parameters r(root, "", "s.json");
    EXPECT_EQ(errorOf([&] { r.object("camera"); }), "s.json: /: missing key 'camera'");
}

TEST(Parameters, ChoicesListTheirNamesAndSuggestOne) {
    const json value = json::parse(R"({"bvh": "sha", "sampling": "jitter", "wrap": "clamp"})");
    Parameters p(value, "/render", "s.json");
    EXPECT_EQ(errorOf([&] { p.choice("bvh", "tree builder", {"sah", "midpoint"}); }),
              "s.json: /render/bvh: unknown tree builder 'sha' (use 'sah' or 'midpoint') (did you mean 'sah'?)");
    EXPECT_EQ(errorOf([&] { p.choice("sampling", "sampling", {"jittered", "regular", "random"}); }),
              "s.json: /render/sampling: unknown sampling 'jitter' (use 'jittered', 'regular' or 'random') "
              "(did you mean 'jittered'?)");
    EXPECT_EQ(p.choice("wrap", "wrap mode", {"repeat", "clamp"}), 1u);
}

TEST(Parameters, ValuesOfTheWrongShapeNameWhatTheyAre) {
    const json value = json::parse(R"({"c": [1, -1, 0], "v": [1, 2], "s": 3, "o": []})");
    Parameters p(value, "/m", "s.json");
    EXPECT_EQ(errorOf([&] { p.color("c", glm::vec3(0.0f)); }), "s.json: /m/c: color components must be >= 0");
    EXPECT_EQ(errorOf([&] { p.vec3("v", glm::vec3(0.0f)); }), "s.json: /m/v: expected an array of 3 numbers, got an array of 2");
    EXPECT_EQ(errorOf([&] { p.string("s"); }), "s.json: /m/s: expected a string, got a number");
    EXPECT_EQ(errorOf([&] { p.object("o"); }), "s.json: /m/o: expected an object, got an array");
    EXPECT_EQ(p.numberOrPair("s", 1.0f), glm::vec2(3.0f));
    EXPECT_EQ(p.numberOrVec3("s", 1.0f), glm::vec3(3.0f));
}

// A key from the file is shown as readable() writes it: a NUL in it (JSON "\u0000") does not end
// the message where it is printed, so the rest, the suggestion included, is still there.
TEST(Parameters, AKeyWithANulIsShownEscapedAndTheMessageGoesOnPastIt) {
    const json value = json::parse(R"({"cent\u0000er": [0, 0, 0]})");
    Parameters p(value, "/objects/0", "s.json");
    p.has("center");
    const std::string message = errorOf([&] { p.finish(); });
    EXPECT_EQ(message.find('\0'), std::string::npos);
    EXPECT_EQ(message, "s.json: /objects/0/cent\\u0000er: unknown key 'cent\\u0000er' (did you mean 'center'?)");
}

// A 10 MB name is cut to its two ends and its length: the message stays one readable line, and
// the "did you mean" does not compare 10 MB against every known name.
TEST(Parameters, AHugeNameIsCutToItsEndsAndItsLengthInTheMessage) {
    const std::string huge = "s" + std::string(10'000'000, 'p') + "here";
    const json value = {{"type", huge}};
    Parameters p(value, "/objects/0", "s.json");
    const std::string message = errorOf([&] { p.choice("type", "object type", {"sphere", "plane"}); });
    EXPECT_LT(message.size(), 400u) << message.substr(0, 400);
    EXPECT_NE(message.find("'s" + std::string(63, 'p') + "..." + std::string(60, 'p') + "here' (10000005 bytes)"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("(use 'sphere' or 'plane')"), std::string::npos) << message;
}

TEST(Parameters, ReadableKeepsShortTextAndEscapesControlCharacters) {
    EXPECT_EQ(readable("brick.png"), "brick.png");
    EXPECT_EQ(readable(std::string(160, 'a')), std::string(160, 'a'));
    EXPECT_EQ(readable("a\nb\tc\x1b[31m"), "a\\nb\\tc\\u001b[31m");
    EXPECT_EQ(quotedText("x"), "'x'");
    // A cut never splits a UTF-8 sequence: 'e' with an acute accent is two bytes, and after one
    // byte of ASCII the 64th byte is the first half of one.
    std::string accents = "x";
    for (int i = 0; i < 100; ++i) {
        accents += "\xc3\xa9";
    }
    const std::string cut = readable(accents);
    EXPECT_EQ(cut.find("\xc3..."), std::string::npos) << cut;
    EXPECT_EQ(cut.substr(0, 66), accents.substr(0, 63) + "...") << cut;
    EXPECT_NE(cut.find(" (201 bytes)"), std::string::npos) << cut;
}

// The scene keys that command-line flags override read their ranges from RenderSettings.hpp, in
// the words the flags use: "must be in [1, 65536], got 70000".
TEST(Parameters, IntegerRangesOfSettingsAreWordedAsTheFlagsWordThem) {
    const json value = json::parse(R"({"spp": 70000})");
    Parameters p(value, "/image", "s.json");
    EXPECT_EQ(errorOf([&] { p.integer("spp", 1, sppRange); }), "s.json: /image/spp: " + sppRange.refusal("70000"));
}

}  // namespace
