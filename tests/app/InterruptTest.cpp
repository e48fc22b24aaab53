// Ctrl-C: a render stops soon after SIGINT or SIGTERM, writes nothing, exits with 130, and the
// next render works. The signal tests run the real binary; their one time bound is generous
// (3 s against the promised 1 s) so that a loaded machine does not fail them.
#include "support/TesseraProcess.hpp"

#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/CancelFlag.hpp"
#include "tessera/render/Renderer.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <set>
#include <string>
#include <thread>
#include <vector>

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
    // The folder's own mesh cache, as runTessera gives (TesseraProcess.hpp).
    std::string cacheHome = "XDG_CACHE_HOME=" + folder.cacheHome().string();
    std::vector<char*> environment = {cacheHome.data()};
    for (char** variable = environ; *variable != nullptr; ++variable) {
        if (std::strncmp(*variable, "XDG_CACHE_HOME=", 15) != 0) {
            environment.push_back(*variable);
        }
    }
    environment.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec.
        const int outFd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int errFd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (outFd < 0 || errFd < 0 || ::chdir(work.c_str()) != 0 || ::dup2(outFd, 1) < 0 || ::dup2(errFd, 2) < 0) {
            ::_exit(127);
        }
        ::execve(argv[0], argv.data(), environment.data());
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

// Starts `tessera ARGUMENTS` in `folder`, sends `signal` half a second after its watcher thread
// exists, and checks that it ends within 3 s, by exit code 130 and not by the signal, with the
// message "tessera: error: interrupted by NAME; LOST", and leaves the folder as `left`.
void expectSignalStops(const TempFolder& folder, const std::vector<std::string>& arguments, int signal,
                       const char* name, const std::string& lost, const std::set<std::string>& left) {
    const pid_t pid = startTessera(folder, arguments);
    ASSERT_GT(pid, 0);
    // The watcher thread is the process's second thread: once it exists, the signals are blocked and
    // waited for. Then give the command a moment to be under way.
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
    EXPECT_NE(err.find(std::string("tessera: error: interrupted by ") + name + "; " + lost), std::string::npos) << err;
    EXPECT_EQ(readText(folder.capture() / "stdout.txt"), "");
    EXPECT_EQ(listTree(folder.work()), left) << "left behind: " << describe(listTree(folder.work()));
}

void expectSignalStopsTheRender(int signal, const char* name) {
    TempFolder folder;
    // About a minute of work on two cores: the signal always lands mid-render.
    expectSignalStops(folder, {"render", defaultScene, "-o", "out.png", "--width", "320", "--height", "240", "--spp",
                               "1024", "-q"},
                      signal, name, "no image written", {});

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

// One pixel of 65536 samples between two facing mirrors, each sample 64 bounces with a shadow ray
// toward each of four lights at every bounce: about 10 s on the project's 2-core machine, all in
// one pixel. A stop checked only between pixels would wait for all of it.
const char* const slowPixel = R"({"camera": {"eye": [0, 0, 0], "look_at": [0, 0, -1], "fov": 40},
  "image": {"width": 1, "height": 1, "spp": 65536}, "render": {"max_depth": 64},
  "materials": {"mirror": {"diffuse": 0.1, "reflectivity": 0.9}},
  "lights": [{"position": [0, 0.5, 0]}, {"position": [0.2, -0.5, 0]}, {"position": [-0.2, 0.3, 0.1]},
             {"position": [0.1, 0.1, -0.1]}],
  "objects": [{"type": "plane", "point": [0, 0, -1], "normal": [0, 0, 1], "material": "mirror"},
              {"type": "plane", "point": [0, 0, 1], "normal": [0, 0, -1], "material": "mirror"},
              {"type": "icosphere", "subdivisions": 6, "radius": 0.05, "center": [0.3, 0.3, 0]}]})";

TEST(Interrupt, SigintStopsInsideAPixelOf65536Samples) {
    TempFolder folder;
    writeText(folder.work() / "pixel.json", slowPixel);
    expectSignalStops(folder, {"render", "pixel.json", "-o", "out.png", "-q"}, SIGINT, "SIGINT", "no image written",
                      {"pixel.json"});
}

// A scene whose loading takes many seconds: one icosphere of 5,242,880 triangles (about 18 s on
// the project's 2-core machine), which no flag can stop midway; `animation` makes it one that
// `tessera animate` takes too. The signal lands while it is generated or its tree is built.
const char* const slowToLoad = R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"width": 8, "height": 6},
  "objects": [{"type": "icosphere", "subdivisions": 9}], "animation": {"frames": 2}})";

class InterruptWhileLoading : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(InterruptWhileLoading, EndsTheCommandAtOnceWithCode130AndNoOutput) {
    TempFolder folder;
    writeText(folder.work() / "slow.json", slowToLoad);
    const std::vector<std::string>& arguments = GetParam();
    const std::string lost = arguments[0] == "render"  ? "no image written"
                             : arguments[0] == "info"  ? "nothing described"
                             : arguments[0] == "bench" ? "the benchmark did not finish"
                                                       : "the frames written before it are complete";
    expectSignalStops(folder, arguments, SIGINT, "SIGINT", lost, {"slow.json"});
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, InterruptWhileLoading,
                         ::testing::Values(std::vector<std::string>{"render", "slow.json", "-o", "out.png", "--stats", "s.json"},
                                           std::vector<std::string>{"animate", "slow.json", "-o", "frames"},
                                           std::vector<std::string>{"info", "slow.json"},
                                           std::vector<std::string>{"bench", "rays", "slow.json"}),
                         [](const ::testing::TestParamInfo<std::vector<std::string>>& param) { return param.param[0]; });

// `tessera animate` mid-frame: before, it died by the signal itself. Now it ends with code 130; the
// frame under way is not written, and its folder, made before the first frame, stays empty.
TEST(Interrupt, SigtermStopsAnAnimationMidFrameWithCode130) {
    TempFolder folder;
    nlohmann::json scene = nlohmann::json::parse(readText(defaultScene));
    scene["animation"] = {{"frames", 2}};
    scene.erase("image");
    writeText(folder.work() / "moving.json", scene.dump());
    expectSignalStops(folder, {"animate", "moving.json", "-o", "frames", "--width", "320", "--height", "240", "--spp", "1024"},
                      SIGTERM, "SIGTERM", "the frames written before it are complete", {"moving.json", "frames"});
}

}  // namespace
