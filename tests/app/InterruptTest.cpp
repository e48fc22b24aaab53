// Ctrl-C: a render stops soon after SIGINT or SIGTERM, writes nothing, exits with 130, and the
// next render works. The signal tests run the real binary; their one time bound is generous
// (3 s against the promised 1 s) so that a loaded machine does not fail them.
#include "support/TesseraProcess.hpp"

#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/CancelFlag.hpp"
#include "tessera/render/Renderer.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace {

using namespace tessera::testing;
using Clock = std::chrono::steady_clock;

const std::string defaultScene = std::string(TESSERA_SOURCE_DIR) + "/scenes/default.json";

TEST(CancelFlag, ARequestBeforeTheRenderStopsItBeforeAnyRay) {
    tessera::SceneDescription description = tessera::loadSceneFile(defaultScene);
    description.render.width = 64;
    description.render.height = 48;
    const tessera::Renderer renderer(description.scene, description.camera, description.render);
    tessera::CancelFlag cancel;
    EXPECT_FALSE(renderer.render(nullptr, &cancel).cancelled);
    cancel.request();
    const tessera::RenderResult result = renderer.render(nullptr, &cancel);
    EXPECT_TRUE(result.cancelled);
    EXPECT_EQ(result.rays.primary, 0u);
    const tessera::RenderResult aov = renderer.renderAov(tessera::Aov::depth, &cancel);
    EXPECT_TRUE(aov.cancelled);
    EXPECT_EQ(aov.rays.primary, 0u);
}

// `tessera ARGUMENTS...` started in `folder.work()`, its output in the capture folder.
pid_t startTessera(const TempFolder& folder, const std::vector<std::string>& arguments) {
    const std::string out = (folder.capture() / "stdout.txt").string();
    const std::string err = (folder.capture() / "stderr.txt").string();
    const std::string work = folder.work().string();
    std::vector<std::string> words = {TESSERA_BINARY};
    words.insert(words.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (std::string& word : words) {
        argv.push_back(word.data());
    }
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec.
        const int outFd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int errFd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (outFd < 0 || errFd < 0 || ::chdir(work.c_str()) != 0 || ::dup2(outFd, 1) < 0 || ::dup2(errFd, 2) < 0) {
            ::_exit(127);
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

// Threads of process `pid` (Linux /proc); 0 once it is gone.
std::size_t threadCount(pid_t pid) {
    std::error_code ec;
    std::size_t count = 0;
    for (auto it = fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec);
         !ec && it != fs::directory_iterator(); it.increment(ec)) {
        ++count;
    }
    return count;
}

// Waits up to `limit` for `pid` to end; false (and the process killed) if it did not.
bool waitFor(pid_t pid, std::chrono::milliseconds limit, int& status) {
    const auto start = Clock::now();
    while (Clock::now() - start < limit) {
        if (::waitpid(pid, &status, WNOHANG) == pid) {
            return true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return false;
}

void expectSignalStopsTheRender(int signal, const char* name) {
    TempFolder folder;
    // About a minute of work on two cores: the signal always lands mid-render.
    const pid_t pid = startTessera(folder, {"render", defaultScene, "-o", "out.png", "--width", "320", "--height",
                                            "240", "--spp", "1024", "-q"});
    ASSERT_GT(pid, 0);
    // The watcher thread is the process's second thread: once it exists, the signals are blocked and
    // waited for. Then give the render a moment to be under way.
    const auto started = Clock::now();
    while (threadCount(pid) < 2 && Clock::now() - started < std::chrono::seconds(20)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_GE(threadCount(pid), 2u) << "tessera did not start its signal thread";
    std::this_thread::sleep_for(std::chrono::milliseconds(500));

    ASSERT_EQ(::kill(pid, signal), 0);
    const auto sent = Clock::now();
    int status = 0;
    const bool ended = waitFor(pid, std::chrono::seconds(20), status);
    const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
    const std::string err = readText(folder.capture() / "stderr.txt");
    ASSERT_TRUE(ended) << "still running 20 s after " << name << "; stderr: " << err;
    EXPECT_LT(seconds, 3.0) << "stopped " << seconds << " s after " << name;
    ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    EXPECT_EQ(WEXITSTATUS(status), 130) << err;
    EXPECT_NE(err.find(std::string("tessera: error: interrupted by ") + name + "; no image written"), std::string::npos)
        << err;
    EXPECT_EQ(listTree(folder.work()), std::set<std::string>{}) << "left behind: " << describe(listTree(folder.work()));

    // The next render in the same folder works and writes its image.
    const RunResult again = runTessera(folder, "render " + shellQuote(defaultScene) + " -o out.png --width 40 --height 30 -q");
    EXPECT_EQ(again.exitCode, 0) << again.err;
    EXPECT_EQ(listTree(folder.work()), std::set<std::string>{"out.png"});
}

TEST(Interrupt, SigintStopsTheRenderWithCode130AndNoFileAndTheNextRenderWorks) {
    expectSignalStopsTheRender(SIGINT, "SIGINT");
}

TEST(Interrupt, SigtermStopsTheRenderTheSameWay) {
    expectSignalStopsTheRender(SIGTERM, "SIGTERM");
}

}  // namespace
