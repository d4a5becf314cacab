#pragma once
/// \file
/// Per-stage timings of the main loop and what the run saw.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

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
    double maxMs = 0;
    bool present = false;  ///< false when the stage never ran (e.g. no compositor)
};

class RunStats {
public:
    /// Storage for `expectedFrames` frames is reserved up front so that
    /// recording a frame does not allocate in the common case.
    explicit RunStats(std::size_t expectedFrames = 4096);

    void recordStage(Stage stage, std::int64_t durationNs);
    void recordFrame(int markers);
    void setWallTime(std::int64_t startNs, std::int64_t endNs);

    std::uint64_t frames() const { return markersPerFrame_.size(); }
    double fps() const;
    Percentiles stagePercentiles(Stage stage) const;
    double meanMarkersPerFrame() const;
    const std::vector<int>& markersPerFrame() const { return markersPerFrame_; }

    /// {"frames":N, "fps":F, "stages":{"video":{"p50_ms":..,"p95_ms":..,"max_ms":..},..},
    ///  "markers_per_frame":{"mean":..,"min":..,"max":..,"histogram":{"0":n,..}}}
    std::string toJson() const;
    void writeJson(const std::filesystem::path& file) const;
    /// Human-readable table for the terminal.
    std::string toTable() const;

private:
    std::array<std::vector<std::int64_t>, kStageCount> stageNs_;
    std::vector<int> markersPerFrame_;
    std::int64_t startNs_ = 0, endNs_ = 0;
};

}  // namespace marq::app
