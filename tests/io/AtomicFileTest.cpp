// Output files are replaced atomically: the new bytes go to a temporary file in the same folder,
// which is then renamed over the old one. Two consequences can be seen from outside, and would be
// lost by a write straight to the final path:
// - the old file's inode is never written: a hard link to it keeps the old bytes;
// - a write that fails part-way (here a small RLIMIT_FSIZE) leaves the previous file as it was.
// The unit tests call writeFileAtomically; the process tests run the tessera binary.
#include "support/TesseraProcess.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/io/AtomicFile.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

namespace {

using namespace tessera::testing;

// A small lit scene (40 x 30; the tests tell renders apart by their size).
std::string sceneText() {
    return R"({"camera": {"eye": [0, 1, 4], "look_at": [0, 0.5, 0], "fov": 45},
               "image": {"width": 40, "height": 30, "spp": 4},
               "lights": [{"position": [2, 4, 3], "intensity": 20}],
               "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0]},
                           {"type": "sphere", "center": [0, 0.6, 0], "radius": 0.6}]})";
}

void writeBytes(const fs::path& path, const std::string& bytes) {
    tessera::writeFileAtomically(bytes.data(), bytes.size(), path.string());
}

TEST(AtomicFile, AHardLinkToTheReplacedFileKeepsItsOldBytes) {
    TempFolder folder;
    const fs::path target = folder.work() / "out.bin";
    const fs::path link = folder.work() / "old.bin";
    writeBytes(target, std::string(5000, 'a'));
    fs::create_hard_link(target, link);
    writeBytes(target, std::string(300, 'b'));
    EXPECT_EQ(readText(target), std::string(300, 'b'));
    EXPECT_TRUE(readText(link) == std::string(5000, 'a')) << "the old file was written over in place";
    EXPECT_EQ(fs::hard_link_count(target), 1u);
    EXPECT_EQ(listTree(folder.work()), (std::set<std::string>{"old.bin", "out.bin"}));
}

TEST(AtomicFile, AWriteOverTheSizeLimitFailsAndLeavesThePreviousFileAndNoTemporary) {
    TempFolder folder;
    const fs::path target = folder.work() / "out.bin";
    const std::string previous(3000, 'p');
    writeBytes(target, previous);
    // The limit applies to this process only in a child: fork, lower RLIMIT_FSIZE, ignore SIGXFSZ
    // (so that write fails with EFBIG instead of killing the child), write 20000 bytes, and report
    // by exit code whether writeFileAtomically threw.
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        ::signal(SIGXFSZ, SIG_IGN);
        const struct rlimit limit{8192, 8192};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        const std::string big(20000, 'n');
        int code = 0;
        try {
            tessera::writeFileAtomically(big.data(), big.size(), target.string());
        } catch (const tessera::Error&) {
            code = 7;
        }
        ::_exit(code);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 7) << "the write past the limit did not fail";
    EXPECT_TRUE(readText(target) == previous) << "the failed write changed the previous file";
    EXPECT_EQ(listTree(folder.work()), std::set<std::string>{"out.bin"});
}

// The renders below run tessera with `prlimit` lowering RLIMIT_FSIZE, from a shell that ignores
// SIGXFSZ first (an ignored signal stays ignored across exec), so that the image write fails with
// EFBIG and tessera reports it. Without `--core=0` a default SIGXFSZ could leave a core file.
std::string limitedTo(int bytes) {
    return "sh -c 'trap \"\" XFSZ; exec \"$0\" \"$@\"' prlimit --fsize=" + std::to_string(bytes) + " --core=0";
}

class AtomicOutput : public ::testing::Test {
protected:
    void SetUp() override { writeText(folder.work() / "scene.json", sceneText()); }
    TempFolder folder;
};

TEST_F(AtomicOutput, RenderingAgainKeepsTheOldImageUnderItsHardLinkAndWritesANewFile) {
    const RunResult first = runTessera(folder, "render scene.json -o out.ppm --quiet");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    const std::string oldBytes = readText(folder.work() / "out.ppm");
    fs::create_hard_link(folder.work() / "out.ppm", folder.work() / "kept.ppm");
    const RunResult second = runTessera(folder, "render scene.json -o out.ppm --quiet --width 20 --height 15");
    ASSERT_EQ(second.exitCode, 0) << second.err;
    const std::string newBytes = readText(folder.work() / "out.ppm");
    EXPECT_EQ(newBytes.rfind("P6\n20 15\n255\n", 0), 0u);
    EXPECT_TRUE(readText(folder.work() / "kept.ppm") == oldBytes) << "the old image was written over in place";
    EXPECT_EQ(fs::hard_link_count(folder.work() / "out.ppm"), 1u);
}

TEST_F(AtomicOutput, StatsFileIsReplacedAtomicallyToo) {
    const RunResult first = runTessera(folder, "render scene.json -o out.ppm --quiet --stats stats.json");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    const std::string oldStats = readText(folder.work() / "stats.json");
    ASSERT_FALSE(oldStats.empty());
    fs::create_hard_link(folder.work() / "stats.json", folder.work() / "kept.json");
    const RunResult second = runTessera(folder, "render scene.json -o out.ppm --quiet --width 20 --stats stats.json");
    ASSERT_EQ(second.exitCode, 0) << second.err;
    EXPECT_NE(readText(folder.work() / "stats.json"), oldStats);  // another width
    EXPECT_TRUE(readText(folder.work() / "kept.json") == oldStats) << "the old stats file was written over in place";
}

TEST_F(AtomicOutput, AnImageWriteCutShortBySizeLimitLeavesThePreviousImageWhole) {
    // 40 x 30 as PFM is 14,400 bytes of pixels; the limit lets 4096 through.
    const RunResult first = runTessera(folder, "render scene.json -o out.pfm --quiet");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    const std::string previous = readText(folder.work() / "out.pfm");
    ASSERT_GT(previous.size(), 14400u);
    const RunResult cut = runTesseraUnder(limitedTo(4096), folder, "render scene.json -o out.pfm --quiet --width 50");
    EXPECT_EQ(cut.exitCode, 1) << cut.err;
    EXPECT_NE(cut.err.find("out.pfm"), std::string::npos) << cut.err;
    EXPECT_TRUE(readText(folder.work() / "out.pfm") == previous) << "a failed write changed the previous image";
    EXPECT_EQ(listTree(folder.work()), (std::set<std::string>{"out.pfm", "scene.json"}));
    // The same render without the limit then replaces it.
    const RunResult again = runTessera(folder, "render scene.json -o out.pfm --quiet --width 50");
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_EQ(readText(folder.work() / "out.pfm").rfind("PF\n50 30\n", 0), 0u);
}

TEST_F(AtomicOutput, AFirstImageWriteCutShortLeavesNoFileAtAll) {
    const RunResult cut = runTesseraUnder(limitedTo(4096), folder, "render scene.json -o out.pfm --quiet");
    EXPECT_EQ(cut.exitCode, 1) << cut.err;
    EXPECT_EQ(listTree(folder.work()), std::set<std::string>{"scene.json"}) << "a partial image was left";
}

}  // namespace
