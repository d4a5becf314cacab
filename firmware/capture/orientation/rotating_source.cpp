#include "marq/capture/rotating_source.h"

#include <algorithm>
#include <cstddef>
#include <utility>

#include "marq/base/error.h"

namespace marq::capture {
namespace {

/// A source plane read in output order: output sample (x, y) is at
/// origin + x * xStep + y * yStep (steps in bytes, either sign).
struct TurnedPlane {
    const std::uint8_t* origin = nullptr;
    std::ptrdiff_t xStep = 0;
    std::ptrdiff_t yStep = 0;
};

/// Source samples of a plane `width` x `height` (sample step `step`, row
/// `stride`), turned clockwise by `degrees`, and read every `xEvery`-th /
/// `yEvery`-th sample of the turned plane (chroma decimation).
TurnedPlane turn(const std::uint8_t* data, int width, int height, std::ptrdiff_t step,
                 std::ptrdiff_t stride, int degrees, int xEvery = 1, int yEvery = 1) {
    TurnedPlane p;
    switch (degrees) {
        case 90:  // output (x, y) = source (y, height - 1 - x)
            p.origin = data + (height - 1) * stride;
            p.xStep = -stride;
            p.yStep = step;
            break;
        case 180:  // source (width - 1 - x, height - 1 - y)
            p.origin = data + (height - 1) * stride + (width - 1) * step;
            p.xStep = -step;
            p.yStep = -stride;
            break;
        default:  // 270: source (width - 1 - y, x)
            p.origin = data + (width - 1) * step;
            p.xStep = stride;
            p.yStep = -step;
            break;
    }
    p.xStep *= xEvery;
    p.yStep *= yEvery;
    return p;
}

/// Writes a `width` x `height` output plane of `kBytes`-byte samples (1 for
/// planes, 2 or 3 for packed RGB pixels, which move whole). Tiles keep both
/// the rows being written and the source columns being read in cache.
template <int kBytes = 1>
void copyTurned(const TurnedPlane& src, int width, int height, std::uint8_t* dst, int dstStride) {
    constexpr int kTile = 32;
    for (int ty = 0; ty < height; ty += kTile) {
        const int yEnd = std::min(height, ty + kTile);
        for (int tx = 0; tx < width; tx += kTile) {
            const int xEnd = std::min(width, tx + kTile);
            for (int y = ty; y < yEnd; ++y) {
                const std::uint8_t* s = src.origin + tx * src.xStep + y * src.yStep;
                std::uint8_t* d = dst + static_cast<std::ptrdiff_t>(y) * dstStride + tx * kBytes;
                for (int x = tx; x < xEnd; ++x, s += src.xStep) {
                    for (int b = 0; b < kBytes; ++b) *d++ = s[b];
                }
            }
        }
    }
}

bool turnsSideways(int degrees) { return degrees == 90 || degrees == 270; }

}  // namespace

int checkedQuarterTurn(int degrees) {
    if (degrees != 0 && degrees != 90 && degrees != 180 && degrees != 270) {
        throw Error("rotation " + std::to_string(degrees) +
                    ": expected 0, 90, 180 or 270 (degrees clockwise)");
    }
    return degrees;
}

RotatingSource::RotatingSource(std::unique_ptr<FrameSource> inner, int degrees, std::size_t buffers)
    : inner_(std::move(inner)), degrees_(checkedQuarterTurn(degrees)), pool_(buffers, {}) {
    if (!inner_) throw Error("rotation: no source to turn");
    if (degrees_ == 0) throw Error("rotation: 0 degrees needs no RotatingSource");
    if (buffers < 2) throw Error("rotation: needs at least 2 buffers");
    const StreamInfo& in = inner_->info();
    info_ = in;
    if (turnsSideways(degrees_)) std::swap(info_.width, info_.height);
    // Packed RGB stays packed RGB (pixels move whole); YUV becomes I420.
    const bool packed = isPackedRgb(in.format);
    const bool colour = in.format != PixelFormat::Grey && !packed;
    if (colour && (in.width % 2 != 0 || in.height % 2 != 0)) {
        throw Error(inner_->describe() + ": rotation of a " + std::to_string(in.width) + "x" +
                    std::to_string(in.height) +
                    " colour picture: width and height must be even (4:2:0 output)");
    }
    info_.format = packed ? in.format : colour ? PixelFormat::Yuv420 : PixelFormat::Grey;

    const int w = info_.width;
    const int h = info_.height;
    const int step = bytesPerPixel(info_.format);
    const std::size_t lumaBytes = static_cast<std::size_t>(w) * h * step;
    const std::size_t chromaBytes = colour ? lumaBytes / 4 : 0;
    storage_.resize(buffers);
    for (std::size_t i = 0; i < buffers; ++i) {
        storage_[i].assign(lumaBytes + 2 * chromaBytes, 128);
        Frame& f = pool_.frameOf(i);
        f.width = w;
        f.height = h;
        f.format = info_.format;
        const std::uint8_t* base = storage_[i].data();
        f.planes[0] = Plane{base, w * step, step, -1, 0};
        f.planeCount = 1;
        if (colour) {
            f.planes[1] = Plane{base + lumaBytes, w / 2, 1, -1, 0};
            f.planes[2] = Plane{base + lumaBytes + chromaBytes, w / 2, 1, -1, 0};
            f.planeCount = 3;
        }
    }
}

RotatingSource::~RotatingSource() = default;

NextResult RotatingSource::next(FrameRef& frame, std::chrono::milliseconds timeout) {
    const NextResult got = inner_->next(innerFrame_, timeout);
    if (got != NextResult::Frame) {
        // A lost camera lets go of its frames: so does the turned copy of one.
        if (inner_->health().state == SourceState::Lost) frame.reset();
        return got;
    }
    frame.reset();
    const std::size_t slot = pool_.findFree();
    if (slot == pool_.size()) {
        throw Error("rotation: all " + std::to_string(pool_.size()) +
                    " buffers are still held downstream; a consumer keeps too many frames");
    }
    const Frame& in = *innerFrame_;
    Frame& out = pool_.frameOf(slot);
    out.sequence = in.sequence;
    out.captureSequence = in.captureSequence;
    out.timestampNs = in.timestampNs;
    out.dequeuedNs = in.dequeuedNs;
    auto* dst = storage_[slot].data();
    const int w = out.width;
    const int h = out.height;

    const Plane& y = in.planes[0];
    const TurnedPlane turned = turn(y.data, in.width, in.height, y.pixelStep, y.stride, degrees_);
    switch (bytesPerPixel(out.format)) {
        case 3: copyTurned<3>(turned, w, h, dst, w * 3); break;
        case 2: copyTurned<2>(turned, w, h, dst, w * 2); break;
        default: copyTurned(turned, w, h, dst, w); break;
    }
    if (out.format == PixelFormat::Yuv420) {
        auto* cb = dst + static_cast<std::size_t>(w) * h;
        auto* cr = cb + static_cast<std::size_t>(w / 2) * (h / 2);
        const int cw = in.width / 2;
        switch (in.format) {
            case PixelFormat::Yuv420:
                copyTurned(
                    turn(in.planes[1].data, cw, in.height / 2, 1, in.planes[1].stride, degrees_),
                    w / 2, h / 2, cb, w / 2);
                copyTurned(
                    turn(in.planes[2].data, cw, in.height / 2, 1, in.planes[2].stride, degrees_),
                    w / 2, h / 2, cr, w / 2);
                break;
            case PixelFormat::Nv12:
                copyTurned(
                    turn(in.planes[1].data, cw, in.height / 2, 2, in.planes[1].stride, degrees_),
                    w / 2, h / 2, cb, w / 2);
                copyTurned(turn(in.planes[1].data + 1, cw, in.height / 2, 2, in.planes[1].stride,
                                degrees_),
                           w / 2, h / 2, cr, w / 2);
                break;
            case PixelFormat::Yuyv: {
                // 4:2:2 chroma is a (width/2) x height plane; turned sideways
                // every second output column, upright every second row, gives 4:2:0.
                const int xEvery = turnsSideways(degrees_) ? 2 : 1;
                const int yEvery = turnsSideways(degrees_) ? 1 : 2;
                copyTurned(turn(y.data + 1, cw, in.height, 4, y.stride, degrees_, xEvery, yEvery),
                           w / 2, h / 2, cb, w / 2);
                copyTurned(turn(y.data + 3, cw, in.height, 4, y.stride, degrees_, xEvery, yEvery),
                           w / 2, h / 2, cr, w / 2);
                break;
            }
            case PixelFormat::Grey:
            case PixelFormat::Rgb24:
            case PixelFormat::Bgr24:
            case PixelFormat::Rgb565: break;
        }
    }
    innerFrame_.reset();
    frame = pool_.publish(slot);
    return NextResult::Frame;
}

std::string RotatingSource::describe() const {
    return inner_->describe() + " turned " + std::to_string(degrees_) + " degrees clockwise";
}

}  // namespace marq::capture
