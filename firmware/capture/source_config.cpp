#include "marq/capture/source_config.h"

#include <cstdio>
#include <string>
#include <vector>

#include "marq/base/config_table.h"

namespace marq::capture {
namespace {

using config::Choice;
using config::Condition;
using config::Field;
using config::nested;
using Keys = config::Keys<SourceConfig>;

const std::vector<Choice<SourceKind>>& kindChoices() {
    static const std::vector<Choice<SourceKind>> choices{
        {"y4m", SourceKind::Y4m},   {"raw", SourceKind::Raw},
        {"v4l2", SourceKind::V4l2}, {"libcamera", SourceKind::Libcamera},
        {"auto", SourceKind::Auto}, {"demo", SourceKind::Demo}};
    return choices;
}

Condition<SourceConfig> camera() {
    return {[](const SourceConfig& s) { return s.live(); }, "source.type: v4l2, libcamera or auto"};
}
Condition<SourceConfig> v4l2() {
    return {[](const SourceConfig& s) { return s.kind == SourceKind::V4l2; }, "source.type: v4l2"};
}
Condition<SourceConfig> libcamera() {
    return {[](const SourceConfig& s) { return s.kind == SourceKind::Libcamera; },
            "source.type: libcamera"};
}
Condition<SourceConfig> recording() {
    return {[](const SourceConfig& s) { return !s.live(); }, "source.type: y4m, raw or demo"};
}
Condition<SourceConfig> recordingFile() {
    return {[](const SourceConfig& s) {
                return s.kind == SourceKind::Y4m || s.kind == SourceKind::Raw;
            },
            "source.type: y4m or raw"};
}

template <typename Member>
auto cam(Member member) {
    return nested(&SourceConfig::camera, member);
}

PixelFormat readFormat(const Field& f) {
    return parsePixelFormat(f.reader.scalar<std::string>(f.node, f.name, "a format name"));
}

FrameSize readMode(const Field& f) {
    const auto text = f.reader.scalar<std::string>(f.node, f.name, "a size WxH");
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w <= 0 ||
        h <= 0)
        f.fail(f.name + ": '" + text + "' is not a size WxH, e.g. 640x480");
    return {w, h};
}

// The camera turns by 180 (its flips); a quarter turn is a pass over each
// frame (capture::RotatingSource) after the flips.
void readRotation(const Field& f, SourceConfig& s) {
    const int degrees = f.reader.scalar<int>(f.node, f.name, "0, 90, 180 or 270");
    if (degrees != 0 && degrees != 90 && degrees != 180 && degrees != 270)
        f.fail(f.name + " must be 0, 90, 180 or 270 (degrees clockwise), got " + f.node.Scalar());
    if (degrees == 90 || degrees == 270) {
        s.turnDegrees = degrees;
    } else {
        s.camera.rotationDegrees = degrees;
    }
}

std::vector<config::Key<SourceConfig>> sourceKeys() {
    using config::Range;
    std::vector<config::Key<SourceConfig>> keys;
    keys.push_back(Keys::choice("type", &SourceConfig::kind, kindChoices(),
                                "y4m or raw: recorded video (marq record); v4l2 or libcamera: a "
                                "camera; auto: the first camera that can stream (libcamera's "
                                "first, else the first V4L2 capture node with one of `formats`; "
                                "`marq cameras` lists them); demo: the built-in demo video, "
                                "rendered once into the cache, with its calibration and marker "
                                "size."));
    keys.push_back(
        Keys::path("path", &SourceConfig::path, "The recording.").onlyWhen(recordingFile()));
    keys.push_back(
        Keys::choice("pacing", &SourceConfig::pacing,
                     {{"realtime", Pacing::RealTime}, {"fast", Pacing::AsFastAsPossible}},
                     "realtime: at the recording's frame rate; fast: as fast as "
                     "the pipeline runs.")
            .onlyWhen(recording()));
    keys.push_back(
        Keys::boolean("loop", &SourceConfig::loop, "Restart at the end.").onlyWhen(recording()));
    keys.push_back(
        Keys::text("device", cam(&CameraConfig::device), "The V4L2 video node.").onlyWhen(v4l2()));
    keys.push_back(Keys::text("camera_id", cam(&CameraConfig::camera),
                              "Camera id as `cam -l` prints it, part of it, or an index; none: "
                              "the first camera.")
                       .onlyWhen(libcamera()));
    keys.push_back(Keys::integer("width", cam(&CameraConfig::width), Range::positive(), "pixels",
                                 "Wanted width: the closest mode is chosen (exact, then the same "
                                 "aspect covering it, then least cropping).")
                       .onlyWhen(camera()));
    keys.push_back(Keys::integer("height", cam(&CameraConfig::height), Range::positive(), "pixels",
                                 "Wanted height, as width.")
                       .onlyWhen(camera()));
    keys.push_back(Keys::list("formats", cam(&CameraConfig::formats), "format names", readFormat,
                              "Preference order; the first the camera offers (V4L2) or accepts "
                              "unchanged (libcamera) is used.",
                              [](const PixelFormat& f) { return std::string(pixelFormatName(f)); })
                       .onlyWhen(camera()));
    keys.push_back(Keys::integer("buffers", cam(&CameraConfig::buffers), Range::between(2, 32), "",
                                 "Capture buffers (V4L2 mmap, libcamera allocated), mapped once.")
                       .onlyWhen(camera()));
    keys.push_back(Keys::list("modes", cam(&CameraConfig::modes), "sizes WxH", readMode,
                              "Choose from these sizes instead of the driver's list (for drivers "
                              "that list sizes they cannot deliver, or none).",
                              [](const FrameSize& m) {
                                  return std::to_string(m.width) + "x" + std::to_string(m.height);
                              })
                       .onlyWhen(v4l2()));
    keys.push_back(Keys::integer("fps", cam(&CameraConfig::fps), Range::positive(),
                                 "frames per second", "Frame interval request; none: the driver's.")
                       .onlyWhen(v4l2()));
    keys.push_back(Keys::boolean("dmabuf", cam(&CameraConfig::exportDmabuf),
                                 "Export every buffer as a dma-buf (VIDIOC_EXPBUF).")
                       .onlyWhen(v4l2()));
    keys.push_back(Keys::integer("exposure", cam(&CameraConfig::exposure), Range::any(),
                                 "100 µs units", "Manual exposure (sets exposure_auto manual).")
                       .onlyWhen(v4l2()));
    keys.push_back(
        Keys::integer("gain", cam(&CameraConfig::gain), Range::any(), "", "V4L2_CID_GAIN.")
            .onlyWhen(v4l2()));
    keys.push_back(Keys::boolean("lock_auto_exposure", cam(&CameraConfig::lockAutoExposure),
                                 "Lock auto exposure (V4L2_CID_3A_LOCK).")
                       .onlyWhen(v4l2()));
    keys.push_back(Keys::integer("exposure_us", cam(&CameraConfig::exposureUs), Range::any(), "µs",
                                 "Manual exposure (turns auto exposure off).")
                       .onlyWhen(libcamera()));
    keys.push_back(Keys::number("analogue_gain", cam(&CameraConfig::analogueGain), Range::any(), "",
                                "Analogue gain factor, e.g. 2.0.")
                       .onlyWhen(libcamera()));
    keys.push_back(
        Keys::custom("rotation", "integer", "0, 90, 180 or 270", "degrees clockwise",
                     "Orientation override: 0 or 180 by the camera (its flips), 90 or 270 by "
                     "the turning pass (one copy per frame).",
                     readRotation,
                     [](const SourceConfig& s) {
                         return std::to_string(s.turnDegrees ? s.turnDegrees
                                                             : s.camera.rotationDegrees);
                     })
            .onlyWhen(camera()));
    keys.push_back(Keys::boolean("hflip", cam(&CameraConfig::horizontalFlip),
                                 "Mirror (V4L2_CID_HFLIP, libcamera's transform).")
                       .onlyWhen(camera()));
    keys.push_back(Keys::boolean("vflip", cam(&CameraConfig::verticalFlip),
                                 "Upside down (V4L2_CID_VFLIP, libcamera's transform).")
                       .onlyWhen(camera()));
    return keys;
}

}  // namespace

std::string_view sourceKindName(SourceKind kind) {
    for (const auto& c : kindChoices())
        if (c.value == kind) return c.name;
    return "?";
}

SourceKind recordingKind(const std::filesystem::path& file) {
    return file.extension() == ".raw" ? SourceKind::Raw : SourceKind::Y4m;
}

const config::Section<SourceConfig>& sourceSection() {
    static const config::Section<SourceConfig> section(
        "source", "Where frames come from: a recording or a camera (V4L2 or libcamera).",
        sourceKeys());
    return section;
}

}  // namespace marq::capture
