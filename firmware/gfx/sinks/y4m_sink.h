#pragma once
/// \file
/// FrameSink writing a 4:2:0 Y4M video (BT.601 full range, chroma centred in
/// each 2x2 block as in JPEG).

#include <cstdint>
#include <filesystem>
#include <vector>

#include "marq/capture/y4m_writer.h"
#include "marq/gfx/frame_sink.h"

namespace marq::gfx {

class Y4mSink final : public FrameSink {
public:
    Y4mSink(const std::filesystem::path& file, int width, int height, int fpsNumerator,
            int fpsDenominator);

    /// Throws marq::Error if the picture size differs from the sink's.
    void write(const FramebufferView& picture) override;
    void close() override;

private:
    int width_;
    int height_;
    int chromaWidth_;
    int chromaHeight_;
    bool closed_ = false;
    std::vector<std::uint8_t> y_, u_, v_;
    capture::Y4mWriter writer_;
};

/// XRGB -> I420 with BT.601 full-range ("JFIF") coefficients; chroma is the
/// average of each 2x2 block (of the pixels that exist at odd edges). Plane
/// sizes: luma width x height, chroma (width+1)/2 x (height+1)/2, tightly
/// packed.
void xrgbToI420(const FramebufferView& picture, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v);

}  // namespace marq::gfx
