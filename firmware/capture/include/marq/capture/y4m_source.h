#pragma once
/// \file
/// Recorded video in YUV4MPEG2 (Y4M): mono (Cmono) and 4:2:0 (C420, C420jpeg,
/// C420paldv, C420mpeg2; no tag means 4:2:0). The file is memory-mapped and
/// frames point into the mapping: the Y plane is used in place.

#include <filesystem>
#include <memory>

#include "marq/capture/frame_source.h"

namespace marq::capture {

class Y4mSource final : public FrameSource {
public:
    /// Opens and validates the stream header and every frame header (so
    /// info().frameCount is exact and a truncated last frame is reported here,
    /// not mid-stream); throws marq::Error ("FILE: byte N: frame K: ...", K
    /// counted from 0) on a missing file or malformed input. The file must not
    /// be truncated while the source is open (the mapping would fault).
    /// With loop=true the stream restarts at the end (sequence and timestamps
    /// keep increasing) — for kiosks that play a demo forever.
    explicit Y4mSource(const std::filesystem::path& file, Pacing pacing = Pacing::AsFastAsPossible,
                       bool loop = false);
    ~Y4mSource() override;
    Y4mSource(const Y4mSource&) = delete;
    Y4mSource& operator=(const Y4mSource&) = delete;

    const StreamInfo& info() const override;
    NextResult next(FrameRef& out, std::chrono::milliseconds timeout) override;
    /// With real-time pacing a timerfd for the next frame's time; -1 otherwise.
    int waitFd() const override;
    std::string describe() const override;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::capture
