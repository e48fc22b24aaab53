// inspectFrameFile: what `tessera animate` finds on disk before it renders, under the input-file
// policy (docs/reliability.md, "Input files"): a frame path that is not a regular file is an error
// found before any frame is rendered, and a FIFO never blocks.

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/io/ImageFile.hpp"

#include "support/TesseraProcess.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace tessera;
namespace fs = std::filesystem;

class FrameFile : public ::testing::Test {
protected:
    std::string path(const std::string& name) const { return (folder_.work() / name).string(); }
    tessera::testing::TempFolder folder_;  // removed with everything in it at the end of the test
};

std::string inspectionError(const std::string& path) {
    try {
        inspectFrameFile(path, 4, 3);
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "no error";
}

TEST_F(FrameFile, MissingCompleteWrongSizeAndTruncatedFramesAreToldApart) {
    EXPECT_EQ(inspectFrameFile(path("frame_0001.png"), 4, 3), FrameFileState::missing);
    writeImage(Image(4, 3), path("frame_0002.png"), PixelEncoding::srgb);
    EXPECT_EQ(inspectFrameFile(path("frame_0002.png"), 4, 3), FrameFileState::complete);
    EXPECT_EQ(inspectFrameFile(path("frame_0002.png"), 5, 3), FrameFileState::wrongSize);
    const auto size = fs::file_size(path("frame_0002.png"));
    fs::resize_file(path("frame_0002.png"), size / 2);
    EXPECT_EQ(inspectFrameFile(path("frame_0002.png"), 4, 3), FrameFileState::unreadable);
}

TEST_F(FrameFile, AFolderOrAFifoInAFramesPlaceIsAnErrorNamingItAndNeverBlocks) {
    fs::create_directories(path("frame_0003.png"));
    EXPECT_EQ(inspectionError(path("frame_0003.png")), path("frame_0003.png") + ": is a folder, not an image");
    ASSERT_EQ(::mkfifo(path("frame_0004.png").c_str(), 0600), 0);
    EXPECT_EQ(inspectionError(path("frame_0004.png")),
              path("frame_0004.png") + ": is a device, a FIFO or a socket, not an image");
}

}  // namespace
