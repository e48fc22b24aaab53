#pragma once

#include <string>
#include <vector>

namespace tessera {

// Frames first to last of an animation, both included (frames count from 1).
struct FrameRange {
    int first = 1;
    int last = 1;
};

// One of `count` shards: the frames f with f mod count = index.
struct Shard {
    int index = 0;
    int count = 1;
};

// `--frames A:B` (A to B), `A:` (A to the end), `:B` (the start to B) or `K` (frame K alone), for an
// animation of `frameCount` frames. Throws a usage error (exit code 2) naming `flag` for text that is
// not one of these or a range outside [1, frameCount] or with A > B.
FrameRange parseFrameRange(const std::string& text, int frameCount, const std::string& flag);

// `--shard I/N` with 0 <= I < N. Throws a usage error naming `flag` otherwise.
Shard parseShard(const std::string& text, const std::string& flag);

// The frames of `range` that belong to `shard`, in increasing order. Over the shards 0 to N - 1 of
// one N these partition the range: every frame is in exactly one.
std::vector<int> selectFrames(const FrameRange& range, const Shard& shard);

// "frame_0007.png": the file of frame `frame` of an animation of `frameCount` frames, numbered with
// four digits, or as many as frameCount has.
std::string frameFileName(int frame, int frameCount);

// What a frame file on disk holds.
enum class FrameFileState {
    missing,
    complete,    // a PNG that decodes in full, of the expected size
    unreadable,  // truncated or damaged: it does not decode
    wrongSize,   // it decodes, at another size than the render's
};

// Decodes the file in full (stb_image), so that a file cut short anywhere is found. A path that
// exists but is not a regular file (a folder, a FIFO, a device) is an input error (exit code 3)
// naming it, found before any frame is rendered: a frame could never be written there.
FrameFileState inspectFrameFile(const std::string& path, int width, int height);

}  // namespace tessera
