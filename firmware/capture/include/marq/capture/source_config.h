#pragma once
/// \file
/// The `source:` section of the pipeline configuration: which frame source
/// and how it is set up. Read from its table (sourceSection(), the keys,
/// ranges and docs of docs/config.md "source"); opened by openSource()
/// (source_factory.h).

#include <filesystem>
#include <string_view>

#include "marq/capture/camera_config.h"
#include "marq/capture/frame_source.h"

namespace marq::config {
template <typename S>
class Section;
}  // namespace marq::config

namespace marq::capture {

enum class SourceKind {
    Y4m,        ///< recorded video, YUV4MPEG2 (y4m_source.h)
    Raw,        ///< recorded video, marq record's raw format (raw_recording.h)
    V4l2,       ///< a camera through V4L2 (v4l2_source.h)
    Libcamera,  ///< a camera through libcamera (libcamera_source.h), when built with it
    /// The first camera that can stream, found when the source opens
    /// (camera_list.h firstCamera()): libcamera's first, else the first V4L2
    /// capture node offering one of the formats.
    Auto,
    /// The built-in demo video (marq/synth/demo_video.h), a y4m recording
    /// rendered on first use. The programs that run the pipeline (marqd,
    /// marq replay) put its path in before the source opens; openSource()
    /// refuses it.
    Demo
};

/// "y4m", "raw", "v4l2", "libcamera", "auto", "demo": the names source.type takes.
std::string_view sourceKindName(SourceKind kind);

/// A recording's kind by its file name: raw for ".raw", y4m otherwise.
SourceKind recordingKind(const std::filesystem::path& file);

struct SourceConfig {
    SourceKind kind = SourceKind::Y4m;
    std::filesystem::path path;                ///< recordings (y4m, raw)
    Pacing pacing = Pacing::AsFastAsPossible;  ///< recordings and the demo
    bool loop = false;                         ///< recordings and the demo: restart at the end
    CameraConfig camera;                       ///< cameras (both backends)
    /// Clockwise quarter turn (90 or 270) the camera cannot make itself:
    /// done by capture::RotatingSource, the one copying pass; 0 otherwise.
    int turnDegrees = 0;

    bool live() const {
        return kind == SourceKind::V4l2 || kind == SourceKind::Libcamera ||
               kind == SourceKind::Auto;
    }
};

/// The table of the `source:` section. Built on first use; immutable after.
const config::Section<SourceConfig>& sourceSection();

}  // namespace marq::capture
