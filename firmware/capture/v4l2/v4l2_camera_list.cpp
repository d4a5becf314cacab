// The V4L2 half of camera_list.h: every video node that captures, with its
// formats, sizes and rates as the driver enumerates them.

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include "marq/base/unique_fd.h"
#include "marq/capture/camera_list.h"
#include "marq/capture/v4l2_source.h"
#include "v4l2_ioctl.h"

namespace marq::capture {
namespace {

using v4l2::xioctl;

std::string fourccText(std::uint32_t fourcc) {
    std::string s;
    for (int i = 0; i < 4; ++i) s += static_cast<char>((fourcc >> (8 * i)) & 0xff);
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

std::string text(const __u8* bytes, std::size_t size) {
    const char* chars = reinterpret_cast<const char*>(bytes);
    return std::string(chars, strnlen(chars, size));
}

// Frames per second of a V4L2 frame interval (seconds per frame), shortest form.
std::string fps(const v4l2_fract& interval) {
    if (interval.numerator == 0) return "?";
    char out[32];
    std::snprintf(out, sizeof out, "%g",
                  static_cast<double>(interval.denominator) / interval.numerator);
    return out;
}

std::vector<std::string> capabilityNames(std::uint32_t caps) {
    static const std::pair<std::uint32_t, const char*> kNames[] = {
        {V4L2_CAP_VIDEO_CAPTURE, "video-capture"},
        {V4L2_CAP_VIDEO_CAPTURE_MPLANE, "video-capture-mplane"},
        {V4L2_CAP_VIDEO_OUTPUT, "video-output"},
        {V4L2_CAP_VIDEO_OUTPUT_MPLANE, "video-output-mplane"},
        {V4L2_CAP_VIDEO_M2M, "video-m2m"},
        {V4L2_CAP_VIDEO_M2M_MPLANE, "video-m2m-mplane"},
        {V4L2_CAP_META_CAPTURE, "meta-capture"},
        {V4L2_CAP_STREAMING, "streaming"},
        {V4L2_CAP_READWRITE, "read-write"},
        {V4L2_CAP_TUNER, "tuner"},
        {V4L2_CAP_AUDIO, "audio"},
        {V4L2_CAP_IO_MC, "io-mc"},
    };
    std::vector<std::string> names;
    for (const auto& [bit, name] : kNames)
        if (caps & bit) names.emplace_back(name);
    return names;
}

std::vector<std::string> ratesAt(int fd, std::uint32_t fourcc, int width, int height) {
    std::vector<std::string> rates;
    v4l2_frmivalenum ival{};
    ival.pixel_format = fourcc;
    ival.width = static_cast<__u32>(width);
    ival.height = static_cast<__u32>(height);
    for (; xioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &ival) == 0; ++ival.index) {
        if (ival.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
            rates.push_back(fps(ival.discrete));
            continue;
        }
        // Longest interval = lowest rate.
        rates.push_back(fps(ival.stepwise.max) + ".." + fps(ival.stepwise.min));
        break;
    }
    return rates;
}

std::vector<CameraMode> modesOf(int fd, std::uint32_t fourcc) {
    std::vector<CameraMode> modes;
    v4l2_frmsizeenum size{};
    size.pixel_format = fourcc;
    for (; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &size) == 0; ++size.index) {
        CameraMode mode;
        if (size.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
            mode.width = static_cast<int>(size.discrete.width);
            mode.height = static_cast<int>(size.discrete.height);
        } else {
            const v4l2_frmsize_stepwise& s = size.stepwise;
            mode.width = static_cast<int>(s.max_width);
            mode.height = static_cast<int>(s.max_height);
            mode.range = std::to_string(s.min_width) + "x" + std::to_string(s.min_height) + ".." +
                         std::to_string(s.max_width) + "x" + std::to_string(s.max_height) +
                         " step " + std::to_string(s.step_width) + "x" +
                         std::to_string(s.step_height);
        }
        mode.rates = ratesAt(fd, fourcc, mode.width, mode.height);
        modes.push_back(std::move(mode));
        if (size.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;  // one range is the whole list
    }
    return modes;
}

// The fourcc's format as marq reads it, if it reads it.
std::optional<PixelFormat> readAs(std::uint32_t fourcc) {
    for (PixelFormat f : kAllPixelFormats) {
        const auto fourccs = v4l2FourccsFor(f);
        if (std::find(fourccs.begin(), fourccs.end(), fourcc) != fourccs.end()) return f;
    }
    return std::nullopt;
}

void describe(int fd, CameraInfo& camera) {
    v4l2_capability caps{};
    if (xioctl(fd, VIDIOC_QUERYCAP, &caps) < 0) {
        camera.problem =
            "not a V4L2 device (VIDIOC_QUERYCAP: " + std::system_category().message(errno) + ")";
        return;
    }
    const std::uint32_t deviceCaps =
        (caps.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps.device_caps : caps.capabilities;
    camera.driver = text(caps.driver, sizeof caps.driver);
    camera.card = text(caps.card, sizeof caps.card);
    camera.bus = text(caps.bus_info, sizeof caps.bus_info);
    camera.capabilities = capabilityNames(deviceCaps);
    const bool multiPlanar = !(deviceCaps & V4L2_CAP_VIDEO_CAPTURE);
    v4l2_fmtdesc desc{};
    desc.type = multiPlanar ? V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE : V4L2_BUF_TYPE_VIDEO_CAPTURE;
    for (; xioctl(fd, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
        CameraFormat format;
        format.name = fourccText(desc.pixelformat);
        format.description = text(desc.description, sizeof desc.description);
        format.readAs = readAs(desc.pixelformat);
        format.modes = modesOf(fd, desc.pixelformat);
        camera.formats.push_back(std::move(format));
    }
    const bool readable = std::any_of(camera.formats.begin(), camera.formats.end(),
                                      [](const CameraFormat& f) { return f.readAs.has_value(); });
    if (!(deviceCaps & V4L2_CAP_STREAMING)) {
        camera.problem = "no streaming I/O";
    } else if (!readable) {
        camera.problem = "offers no format marq reads";
    } else {
        camera.canStream = true;
    }
}

// Capture nodes only: cameras, capture cards. Memory-to-memory devices
// (codecs, scalers) report capture queues too but take their frames from
// an output queue, not from a sensor.
bool capturesVideo(int fd) {
    v4l2_capability caps{};
    if (xioctl(fd, VIDIOC_QUERYCAP, &caps) < 0) return false;
    const std::uint32_t c =
        (caps.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps.device_caps : caps.capabilities;
    if (c & (V4L2_CAP_VIDEO_M2M | V4L2_CAP_VIDEO_M2M_MPLANE)) return false;
    return (c & (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_CAPTURE_MPLANE)) != 0;
}

// video2 before video10.
std::vector<std::filesystem::path> videoNodes(const std::filesystem::path& directory) {
    std::vector<std::pair<long, std::filesystem::path>> nodes;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(directory, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("video", 0) != 0 || name.size() == 5) continue;
        if (!std::all_of(name.begin() + 5, name.end(), [](char c) { return c >= '0' && c <= '9'; }))
            continue;
        nodes.emplace_back(std::stol(name.substr(5)), entry.path());
    }
    std::sort(nodes.begin(), nodes.end());
    std::vector<std::filesystem::path> paths;
    paths.reserve(nodes.size());
    for (auto& [number, path] : nodes) paths.push_back(std::move(path));
    return paths;
}

}  // namespace

std::vector<CameraInfo> listV4l2Cameras(const std::filesystem::path& directory) {
    std::vector<CameraInfo> cameras;
    for (const std::filesystem::path& node : videoNodes(directory)) {
        CameraInfo camera;
        camera.kind = SourceKind::V4l2;
        camera.id = node.string();
        const UniqueFd fd(::open(node.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
        if (fd.get() < 0) {
            // Listed all the same: a camera the user may not open is still a camera.
            camera.problem = "cannot open: " + std::system_category().message(errno);
            cameras.push_back(std::move(camera));
            continue;
        }
        if (!capturesVideo(fd.get())) continue;
        describe(fd.get(), camera);
        cameras.push_back(std::move(camera));
    }
    return cameras;
}

}  // namespace marq::capture
