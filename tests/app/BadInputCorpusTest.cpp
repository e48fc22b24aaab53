// The bad-input corpus (tests/data/bad/MANIFEST): every case runs through the real tessera binary
// and must end in time with its exit code and message, never a crash, and leave no file behind.
#include "support/TesseraProcess.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace tessera::testing;

const fs::path corpusFolder = fs::path(TESSERA_SOURCE_DIR) / "tests" / "data" / "bad";

struct CorpusCase {
    std::string name;
    std::string setup;      // "-", "folder PATH" or "unreadable PATH"
    std::string arguments;  // after `tessera`
    int exitCode = 0;
    std::vector<std::string> fragments;
    int line = 0;  // in the manifest
};

std::ostream& operator<<(std::ostream& out, const CorpusCase& c) {
    return out << c.name << " (MANIFEST line " << c.line << ")";
}

std::string trim(const std::string& text) {
    const auto first = text.find_first_not_of(" \t");
    const auto last = text.find_last_not_of(" \t");
    return first == std::string::npos ? "" : text.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& text, const std::string& separator) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t at = text.find(separator); at != std::string::npos; at = text.find(separator, start)) {
        parts.push_back(trim(text.substr(start, at - start)));
        start = at + separator.size();
    }
    parts.push_back(trim(text.substr(start)));
    return parts;
}

// The manifest's cases; a line that does not parse becomes a case named after it that fails.
std::vector<CorpusCase> readManifest() {
    std::vector<CorpusCase> cases;
    std::ifstream in(corpusFolder / "MANIFEST");
    std::string text;
    int lineNumber = 0;
    while (std::getline(in, text)) {
        ++lineNumber;
        if (trim(text).empty() || trim(text)[0] == '#') {
            continue;
        }
        const std::vector<std::string> fields = split(text, " | ");
        CorpusCase c;
        c.line = lineNumber;
        if (fields.size() != 5 || fields[0].empty() || fields[3].empty() ||
            fields[3].find_first_not_of("0123456789") != std::string::npos) {
            c.name = "MalformedManifestLine" + std::to_string(lineNumber);
            c.exitCode = -2;
        } else {
            c.name = fields[0];
            c.setup = fields[1];
            c.arguments = fields[2];
            c.exitCode = std::stoi(fields[3]);
            c.fragments = split(fields[4], "; ");
        }
        cases.push_back(c);
    }
    return cases;
}

// gtest names allow letters, digits and '_' only.
std::string testName(const std::string& name) {
    std::string result = name;
    std::replace_if(result.begin(), result.end(), [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); }, '_');
    return result;
}


TEST(BadInputCorpus, ManifestHasCasesAndEveryCorpusFileIsUsed) {
    const std::vector<CorpusCase> cases = readManifest();
    ASSERT_GE(cases.size(), 30u) << "no MANIFEST at " << (corpusFolder / "MANIFEST");
    std::string everything = readText(corpusFolder / "MANIFEST");
    for (const auto& entry : fs::directory_iterator(corpusFolder)) {
        const std::string ext = entry.path().extension().string();
        if (ext == ".json" || ext == ".obj") {
            everything += readText(entry.path());  // scenes name their OBJ files, OBJ files their MTLs
        }
    }
    for (const auto& entry : fs::directory_iterator(corpusFolder)) {
        const std::string name = entry.path().filename().string();
        if (name == "MANIFEST" || name == "generate-binary-cases.py") {
            continue;
        }
        EXPECT_NE(everything.find(name), std::string::npos) << name << " is named by no case";
    }
}

class BadInputCorpusTest : public ::testing::TestWithParam<CorpusCase> {};

TEST_P(BadInputCorpusTest, EndsWithItsExitCodeAndMessageAndLeavesNoFile) {
    const CorpusCase& c = GetParam();
    ASSERT_NE(c.exitCode, -2) << "MANIFEST line " << c.line << " is not 'name | setup | arguments | exit code | fragments'";
    TempFolder folder;
    for (const auto& entry : fs::directory_iterator(corpusFolder)) {
        fs::copy_file(entry.path(), folder.work() / entry.path().filename());
    }
    if (c.setup.rfind("folder ", 0) == 0) {
        fs::create_directories(folder.work() / c.setup.substr(7));
    } else if (c.setup.rfind("unreadable ", 0) == 0) {
        const fs::path locked = folder.work() / c.setup.substr(11);
        fs::copy_file(corpusFolder / "valid.json", locked);
        fs::permissions(locked, fs::perms::none);
        if (std::ifstream(locked).good()) {
            GTEST_SKIP() << "this process can read a file of mode 000 (it runs as root or with CAP_DAC_OVERRIDE), "
                            "so tessera would too";
        }
    } else if (c.setup.rfind("textures ", 0) == 0) {
        std::istringstream names(c.setup.substr(9));
        std::string name;
        while (names >> name) {
            fs::copy_file(corpusFolder.parent_path() / "textures" / name, folder.work() / name);
        }
    } else {
        ASSERT_EQ(c.setup, "-") << "unknown setup at MANIFEST line " << c.line;
    }
    const std::set<std::string> before = listTree(folder.work());

    const RunResult run = runTessera(folder, c.arguments);

    ASSERT_NE(run.exitCode, 124) << "hung: still running after 60 s";
    EXPECT_EQ(run.exitCode, c.exitCode) << "stderr: " << run.err;
    const std::vector<std::string> message = lines(run.err);
    ASSERT_FALSE(message.empty()) << "nothing on stderr";
    const std::set<std::string> after = listTree(folder.work());
    if (c.exitCode == 0) {
        for (const std::string& fragment : c.fragments) {
            EXPECT_NE(run.err.find(fragment), std::string::npos) << "'" << fragment << "' missing from:\n" << run.err;
        }
        std::set<std::string> expected = before;
        expected.insert("out.png");
        EXPECT_EQ(after, expected) << "files: " << describe(after);
    } else {
        EXPECT_EQ(message.size(), 1u) << run.err;
        EXPECT_EQ(message[0].rfind("tessera: error: ", 0), 0u) << message[0];
        for (const std::string& fragment : c.fragments) {
            EXPECT_NE(message[0].find(fragment), std::string::npos) << "'" << fragment << "' missing from: " << message[0];
        }
        EXPECT_EQ(run.out, "") << "errors belong on stderr";
        EXPECT_EQ(after, before) << "left behind: " << describe(after);
    }
}

INSTANTIATE_TEST_SUITE_P(Manifest, BadInputCorpusTest, ::testing::ValuesIn(readManifest()),
                         [](const ::testing::TestParamInfo<CorpusCase>& param) { return testName(param.param.name); });

}  // namespace
