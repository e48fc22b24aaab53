#pragma once
// Helpers for tests that run the real `tessera` executable (TESSERA_BINARY) in a folder of their
// own: CommandLineTest, BadInputCorpusTest, InterruptTest, AnimationTest and DistributedTest. Each run's stdout and stderr go to files in a capture
// folder apart from the work folder, so that any stray file the program leaves shows up in the
// work folder's listing.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace tessera::testing {

namespace fs = std::filesystem;

// A fresh folder named after the running test and this process, removed at the end of the test.
class TempFolder {
public:
    TempFolder() {
        const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string("tessera-") + info->test_suite_name() + "-" + info->name();
        for (char& c : name) {
            if (c == '/' || c == ' ') {
                c = '_';
            }
        }
        root_ = fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
        fs::remove_all(root_);
        fs::create_directories(root_ / "work");
        fs::create_directories(root_ / "capture");
    }
    ~TempFolder() {
        std::error_code ec;
        // A test may have left a file of mode 000 or a folder without write permission.
        for (auto it = fs::recursive_directory_iterator(root_, ec); !ec && it != fs::recursive_directory_iterator();
             it.increment(ec)) {
            fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
        }
        fs::remove_all(root_, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;

    fs::path work() const { return root_ / "work"; }
    fs::path capture() const { return root_ / "capture"; }
    // The XDG_CACHE_HOME of the runs in this folder (made by the first that caches a mesh): the
    // mesh cache is then the test's own, empty at its start, whatever earlier runs left elsewhere.
    fs::path cacheHome() const { return root_ / "cache"; }

private:
    fs::path root_;
};

inline std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

inline void writeText(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

// The lines of `text`, without their line ends.
inline std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> result;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        result.push_back(line);
    }
    return result;
}

inline std::string shellQuote(const std::string& text) {
    std::string quoted = "'";
    for (const char c : text) {
        quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return quoted + "'";
}

struct RunResult {
    int exitCode = -1;  // -1: did not exit normally
    std::string out;
    std::string err;
};

// Runs `LAUNCHER tessera ARGUMENTS` (shell words, quoted as needed) in `folder.work()`, with the
// folder's own mesh cache (XDG_CACHE_HOME = folder.cacheHome()), killed after
// `timeoutSeconds` (exit code 124, GNU timeout's, then means it hung). LAUNCHER is empty, or a
// command that starts tessera, such as mpirun with its options.
inline RunResult runTesseraUnder(const std::string& launcher, const TempFolder& folder, const std::string& arguments,
                                 int timeoutSeconds = 60) {
    const fs::path out = folder.capture() / "stdout.txt";
    const fs::path err = folder.capture() / "stderr.txt";
    const std::string command = "cd " + shellQuote(folder.work().string()) +
                                " && export XDG_CACHE_HOME=" + shellQuote(folder.cacheHome().string()) + " && timeout -k 5 " +
                                std::to_string(timeoutSeconds) + " " + launcher + " " + shellQuote(TESSERA_BINARY) +
                                " " + arguments + " > " + shellQuote(out.string()) + " 2> " + shellQuote(err.string()) +
                                " < /dev/null";
    const int status = std::system(command.c_str());
    RunResult result;
    if (status != -1 && WIFEXITED(status)) {
        result.exitCode = WEXITSTATUS(status);
    }
    result.out = readText(out);
    result.err = readText(err);
    return result;
}

inline RunResult runTessera(const TempFolder& folder, const std::string& arguments, int timeoutSeconds = 60) {
    return runTesseraUnder("", folder, arguments, timeoutSeconds);
}

// The names in `folder` and below, relative to it ("a", "a/b").
inline std::set<std::string> listTree(const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& entry : fs::recursive_directory_iterator(folder)) {
        names.insert(fs::relative(entry.path(), folder).string());
    }
    return names;
}

inline std::string describe(const std::set<std::string>& names) {
    std::string text = "{";
    for (const std::string& name : names) {
        text += (text.size() > 1 ? ", " : "") + name;
    }
    return text + "}";
}

}  // namespace tessera::testing
