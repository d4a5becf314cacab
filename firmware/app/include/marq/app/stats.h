#pragma once
/// \file
/// Per-stage timings of the main loop and what the run saw.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "marq/capture/frame_source.h"

namespace marq::app {

/// The steps of one frame (thesis Figure 6.3) that exist so far; the
/// application update is not built yet. Network is the shared state's share
/// of a frame: sending the requests early plus taking the replies late.
/// CaptureLatency is not a step: the time from the driver handing over the
/// buffer (dequeue) to tracking starting on it, recorded for live sources.
enum class Stage : int {
    Video,
    Tracking,
    Render,
    Overlay,
    Present,
    Frame,
    CaptureLatency,
    Network
};
constexpr int kStageCount = 8;
std::string_view stageName(Stage stage);

struct Percentiles {
    double p50Ms = 0;
    double p95Ms = 0;
    double p99Ms = 0;
    double maxMs = 0;
    bool present = false;  ///< false when the stage never ran (e.g. no compositor)
};

/// Memory is fixed when the stats are made: a daemon running for months
/// must not grow with every frame. Each stage keeps the newest
/// `window` samples (a ring); the percentiles are over those, frame counts,
/// maxima and the markers per frame over the whole run.
class RunStats {
public:
    /// `window` samples per stage, allocated here: a finite recording's
    /// frame count keeps every sample; 4096 is 2.3 min at 30 fps.
    explicit RunStats(std::size_t window = 4096);

    void recordStage(Stage stage, std::int64_t durationNs);
    void recordFrame(int markers);
    void setWallTime(std::int64_t startNs, std::int64_t endNs);
    /// What the source lost (capture::FrameSource::captureCounters), at the end of the run.
    void setCapture(const capture::CaptureCounters& counters) { capture_ = counters; }
    const capture::CaptureCounters& capture() const { return capture_; }

    std::uint64_t frames() const { return frames_; }
    double fps() const;
    /// Over the window; maxMs over the run. Allocates (a sorted copy).
    Percentiles stagePercentiles(Stage stage) const;
    /// Over the samples recorded since stageSamples(stage) was `since` (as
    /// many of them as the window still holds); maxMs over those too.
    Percentiles stagePercentilesSince(Stage stage, std::uint64_t since) const;
    /// Samples recorded for `stage` so far.
    std::uint64_t stageSamples(Stage stage) const {
        return stages_[static_cast<int>(stage)].recorded;
    }
    double meanMarkersPerFrame() const;

    /// {"frames":N, "fps":F, "capture":{"dropped":D,"stalls":S},
    /// "stages":{"video":{"p50_ms":..,"p95_ms":..,"max_ms":..},..},
    ///  "markers_per_frame":{"mean":..,"min":..,"max":..,"histogram":{"0":n,..}}}
    std::string toJson() const;
    void writeJson(const std::filesystem::path& file) const;
    /// Human-readable table for the terminal.
    std::string toTable() const;

private:
    struct StageSamples {
        std::vector<std::int64_t> ring;  ///< the newest samples, window long
        std::uint64_t recorded = 0;      ///< ring[recorded % size] is written next
        std::int64_t maxNs = 0;
    };
    Percentiles percentiles(const StageSamples& samples, std::uint64_t since,
                            std::int64_t maxNs) const;

    std::array<StageSamples, kStageCount> stages_;
    std::uint64_t frames_ = 0;
    std::uint64_t markersTotal_ = 0;
    int markersMin_ = 0, markersMax_ = 0;
    /// Frames by marker count; sized once for 256 markers, grows only past that.
    std::vector<std::uint64_t> markersHistogram_;
    std::int64_t startNs_ = 0, endNs_ = 0;
    capture::CaptureCounters capture_;
};

}  // namespace marq::app
