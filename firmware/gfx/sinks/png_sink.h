#pragma once
/// \file
/// FrameSink writing one RGB PNG per picture: DIR/frame_000000.png, ...

#include <cstdint>
#include <filesystem>
#include <vector>

#include "marq/gfx/frame_sink.h"

namespace marq::gfx {

class PngSink final : public FrameSink {
public:
    /// The directory must exist (createFrameSink creates it).
    PngSink(const std::filesystem::path& directory, int width, int height);

    /// Throws marq::Error on a size mismatch or a failed write.
    void write(const FramebufferView& picture) override;
    void close() override;

private:
    void formatPaths();

    std::filesystem::path directory_;
    int width_;
    int height_;
    std::uint64_t frames_ = 0;
    bool closed_ = false;
    std::vector<std::uint8_t> row_;
    // File names are formatted into these fixed buffers so that write() does
    // not allocate for them.
    std::vector<char> path_;
    std::vector<char> tmpPath_;
};

}  // namespace marq::gfx
