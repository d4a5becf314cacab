// `marq bench gfx`: milliseconds per frame for the thesis' benchmark ladder
// (table 6.3: empty frame, video background, video + overlay, textured cube,
// a ~2.5k and a ~27k triangle textured model) on every headless compositor
// backend, and the software video background's throughput against memcpy
// for every capture format (grey as grey, YUV through BT.601, packed RGB).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/marker_content.h"
#include "marq/gfx/primitives.h"
#include "marq/track/detection.h"

namespace marq::app {
namespace {

struct Size {
    int width, height;
};

CameraModel benchCamera(Size size) {
    CameraModel camera;
    camera.width = size.width;
    camera.height = size.height;
    camera.fx = camera.fy = 0.9 * size.width;
    camera.cx = (size.width - 1) / 2.0;
    camera.cy = (size.height - 1) / 2.0;
    return camera;
}

// Three markers side by side, 0.5 m away, turned so that three cube faces
// show; their image corners from the camera, as the tracker would give.
std::vector<track::Detection> benchDetections(const CameraModel& camera, int count) {
    std::vector<track::Detection> detections;
    for (int i = 0; i < count; ++i) {
        track::Detection d;
        d.id = i;
        d.hasPose = true;
        const Mat3 facing = Vec3(1, -1, -1).asDiagonal();
        d.markerToCamera.R = facing * Eigen::AngleAxisd(0.5, Vec3::UnitY()).toRotationMatrix() *
                             Eigen::AngleAxisd(-0.4, Vec3::UnitX()).toRotationMatrix();
        d.markerToCamera.t = Vec3(-0.12 + 0.12 * i, 0.02, 0.5);
        const auto corners = markerCornersInMarkerFrame(0.08);
        for (std::size_t c = 0; c < 4; ++c) {
            d.corners[c] = camera.project(d.markerToCamera.apply(corners[c])).value_or(Vec2(0, 0));
        }
        detections.push_back(d);
    }
    return detections;
}

/// A frame of `format` over `bytes` (resized here, once per size): a
/// gradient in every plane, so the colour path converts varying chroma.
capture::Frame benchFrame(Size size, capture::PixelFormat format,
                          std::vector<std::uint8_t>& bytes) {
    const int w = size.width;
    const int h = size.height;
    const int cw = (w + 1) / 2;
    const int ch = (h + 1) / 2;
    const int step = capture::bytesPerPixel(format);
    const int stride = format == capture::PixelFormat::Yuyv ? 4 * cw : w * step;
    std::size_t total = static_cast<std::size_t>(stride) * h;
    if (format == capture::PixelFormat::Nv12) total += static_cast<std::size_t>(2 * cw) * ch;
    if (format == capture::PixelFormat::Yuv420) total += static_cast<std::size_t>(2 * cw) * ch;
    bytes.resize(total);
    for (std::size_t i = 0; i < total; ++i)
        bytes[i] = static_cast<std::uint8_t>((i * 7 + i / 640) & 0xFF);
    capture::Frame frame;
    frame.width = w;
    frame.height = h;
    frame.format = format;
    frame.planes[0] = {bytes.data(), stride, step};
    frame.planeCount = 1;
    const std::uint8_t* chroma = bytes.data() + static_cast<std::size_t>(stride) * h;
    if (format == capture::PixelFormat::Nv12) {
        frame.planes[1] = {chroma, 2 * cw};
        frame.planeCount = 2;
    } else if (format == capture::PixelFormat::Yuv420) {
        frame.planes[1] = {chroma, cw};
        frame.planes[2] = {chroma + static_cast<std::size_t>(cw) * ch, cw};
        frame.planeCount = 3;
    }
    return frame;
}

struct Row {
    const char* name;
    std::function<void(gfx::Compositor&)> draw;
    long triangles;
};

double runRow(gfx::Compositor& compositor, const Row& row, int frames, double& p95) {
    std::vector<double> ms;
    ms.reserve(static_cast<std::size_t>(frames));
    row.draw(compositor);  // warm-up: GL copies, first-touch of memory
    (void)compositor.finish();
    for (int i = 0; i < frames; ++i) {
        const std::int64_t t0 = monotonicNs();
        row.draw(compositor);
        (void)compositor.finish();
        ms.push_back(static_cast<double>(monotonicNs() - t0) * 1e-6);
    }
    p95 = percentileOf(ms, 0.95);
    return percentileOf(ms, 0.5);
}

}  // namespace

int benchGfx(int argc, char** argv) {
    ArgParser args("marq bench gfx",
                   "Milliseconds per frame (p50, p95) of the thesis' benchmark ladder on every\n"
                   "compositor backend that runs headless here (software, and egl when an EGL\n"
                   "display can be made), at 640x480 and 1280x720. A frame is the draws of the\n"
                   "row plus finish() (for egl that includes reading the picture back). Then the\n"
                   "software video background's write throughput against a memcpy of the same\n"
                   "bytes, for every capture format.");
    args.integerOption("frames", "N", "frames per row (default 60)");
    args.option("backends", "LIST", "comma-separated backends (default: software,egl)");
    if (!args.parse(argc, argv)) return kExitOk;
    const long frames = args.integer("frames", 60);
    if (frames < 1) throw args.usageError("marq bench gfx: --frames must be at least 1");
    std::vector<std::string> backends;
    {
        const std::string list = args.value("backends").value_or("software,egl");
        std::size_t start = 0;
        while (start <= list.size()) {
            const std::size_t comma = std::min(list.find(',', start), list.size());
            if (comma > start) backends.push_back(list.substr(start, comma - start));
            start = comma + 1;
        }
    }

    std::fputs(benchHeader("gfx", argc, argv).c_str(), stdout);
    std::printf("| backend | size | scene | triangles | p50 ms | p95 ms | fps (p50) |\n");
    std::printf("|---|---|---|---:|---:|---:|---:|\n");

    const gfx::Mesh model2k = gfx::uvSphere(50, 26);
    const gfx::Mesh model27k = gfx::uvSphere(150, 91);
    const gfx::Texture texture = gfx::checkerTexture(256);
    std::string skipped;
    for (const Size size : {Size{640, 480}, Size{1280, 720}}) {
        const CameraModel camera = benchCamera(size);
        std::vector<std::uint8_t> luma(static_cast<std::size_t>(size.width) * size.height);
        for (int y = 0; y < size.height; ++y) {
            for (int x = 0; x < size.width; ++x) {
                luma[static_cast<std::size_t>(y) * size.width + x] =
                    static_cast<std::uint8_t>((x + 2 * y) & 0xFF);
            }
        }
        capture::Frame frame;
        frame.width = size.width;
        frame.height = size.height;
        frame.planes[0] = {luma.data(), size.width};
        frame.planeCount = 1;
        std::vector<std::uint8_t> nv12Bytes;
        const capture::Frame nv12 = benchFrame(size, capture::PixelFormat::Nv12, nv12Bytes);
        const auto markers = benchDetections(camera, 3);
        const std::span<const track::Detection> one(markers.data() + 1, 1);
        // The content as the frame loop builds it, each frame.
        const gfx::MarkerScene cubes(0.08);
        gfx::DrawList cubeList;
        gfx::RectList overlay;
        const auto modelList = [&](const gfx::Mesh& mesh) {
            gfx::DrawList list;
            gfx::DrawItem item;
            item.mesh = &mesh;
            item.modelView = gfx::Mat4f::Identity();
            item.modelView.topLeftCorner<3, 3>() =
                0.12F * Eigen::AngleAxisf(0.6F, gfx::Vec3f::UnitY()).toRotationMatrix();
            item.modelView(2, 3) = 0.45F;
            item.material.texture = &texture;
            item.material.diffuse = gfx::Vec4f(1.0F, 0.8F, 0.6F, 1.0F);
            list.items.push_back(item);
            list.light.towardsLight = gfx::Vec3f(-0.3F, -0.5F, -0.8F).normalized();
            return list;
        };
        const gfx::DrawList list2k = modelList(model2k);
        const gfx::DrawList list27k = modelList(model27k);
        const std::vector<Row> rows = {
            {"empty frame", [](gfx::Compositor&) {}, 0},
            {"video background", [&](gfx::Compositor& c) { c.drawVideo(frame); }, 0},
            {"video background, NV12 colour", [&](gfx::Compositor& c) { c.drawVideo(nv12); }, 0},
            {"video + overlay (3 markers)",
             [&](gfx::Compositor& c) {
                 c.drawVideo(frame);
                 overlay.reset(frame.width, frame.height);
                 gfx::drawMarkerOverlay(overlay, markers);
                 c.drawRects(overlay);
             },
             0},
            {"video + textured cube",
             [&](gfx::Compositor& c) {
                 c.drawVideo(frame);
                 cubes.build(one, cubeList);
                 c.drawMeshes(cubeList);
             },
             12},
            {"video + 2.5k-triangle model",
             [&](gfx::Compositor& c) {
                 c.drawVideo(frame);
                 c.drawMeshes(list2k);
             },
             static_cast<long>(model2k.indices.size() / 3)},
            {"video + 27k-triangle model",
             [&](gfx::Compositor& c) {
                 c.drawVideo(frame);
                 c.drawMeshes(list27k);
             },
             static_cast<long>(model27k.indices.size() / 3)},
        };
        for (const std::string& backend : backends) {
            gfx::CompositorConfig config;
            config.backend = backend;
            config.width = size.width;
            config.height = size.height;
            config.camera = camera;
            std::unique_ptr<gfx::Compositor> compositor;
            try {
                compositor = gfx::createCompositor(config);
            } catch (const Error& e) {
                if (skipped.find(backend) == std::string::npos)
                    skipped += "# skipped " + backend + ": " + e.what() + "\n";
                continue;
            }
            for (const Row& row : rows) {
                double p95 = 0;
                const double p50 = runRow(*compositor, row, static_cast<int>(frames), p95);
                std::printf("| %s | %dx%d | %s | %ld | %.2f | %.2f | %.0f |\n", backend.c_str(),
                            size.width, size.height, row.name, row.triangles, p50, p95,
                            p50 > 0 ? 1000.0 / p50 : 0.0);
            }
        }
    }
    std::fputs(skipped.c_str(), stdout);

    // The software video background writes 4 bytes per pixel (and reads
    // 1 to 3); memcpy moves the same 4 bytes per pixel.
    std::printf(
        "\n| size | format | software video background GB/s (written) | memcpy GB/s | ratio |\n");
    std::printf("|---|---|---:|---:|---:|\n");
    for (const Size size : {Size{640, 480}, Size{1280, 720}}) {
        gfx::CompositorConfig config;
        config.width = size.width;
        config.height = size.height;
        auto compositor = gfx::createCompositor(config);
        const std::size_t pixels = static_cast<std::size_t>(size.width) * size.height;
        std::vector<std::uint32_t> from(pixels, 1), to(pixels, 0);
        std::vector<std::uint8_t> bytes;
        for (const capture::PixelFormat format : capture::kAllPixelFormats) {
            const capture::Frame frame = benchFrame(size, format, bytes);
            std::vector<double> videoMs, copyMs;
            const int reps = static_cast<int>(std::max(frames, 20L)) * 4;
            for (int i = 0; i < reps; ++i) {
                std::int64_t t0 = monotonicNs();
                compositor->drawVideo(frame);
                videoMs.push_back(static_cast<double>(monotonicNs() - t0) * 1e-6);
                t0 = monotonicNs();
                std::memcpy(to.data(), from.data(), pixels * 4);
                copyMs.push_back(static_cast<double>(monotonicNs() - t0) * 1e-6);
                from[static_cast<std::size_t>(i) % pixels] += to[pixels - 1];  // keep the copy live
            }
            const double written = static_cast<double>(pixels) * 4;
            const double video = written / (percentileOf(videoMs, 0.5) * 1e6);
            const double copy = written / (percentileOf(copyMs, 0.5) * 1e6);
            std::printf("| %dx%d | %s | %.2f | %.2f | %.2f |\n", size.width, size.height,
                        std::string(capture::pixelFormatName(format)).c_str(), video, copy,
                        video / copy);
        }
    }
    return 0;
}

}  // namespace marq::app
