#include "marq/app/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "marq/base/error.h"

namespace marq::app {

std::string_view stageName(Stage stage) {
    switch (stage) {
        case Stage::Video: return "video";
        case Stage::Tracking: return "tracking";
        case Stage::Render: return "render";
        case Stage::Overlay: return "overlay";
        case Stage::Present: return "present";
        case Stage::Frame: return "frame";
        case Stage::CaptureLatency: return "dequeue_to_tracking";
        case Stage::Network: return "network";
    }
    return "unknown";
}

RunStats::RunStats(std::size_t window) {
    // Filled now, so the pages are resident from the start, not touched
    // one frame at a time.
    for (auto& stage : stages_) stage.ring.assign(std::max<std::size_t>(window, 1), 0);
    markersHistogram_.assign(256, 0);
}

void RunStats::recordStage(Stage stage, std::int64_t durationNs) {
    StageSamples& s = stages_[static_cast<int>(stage)];
    s.ring[s.recorded % s.ring.size()] = durationNs;
    ++s.recorded;
    s.maxNs = std::max(s.maxNs, durationNs);
}

void RunStats::recordFrame(int markers) {
    markersMin_ = frames_ == 0 ? markers : std::min(markersMin_, markers);
    markersMax_ = frames_ == 0 ? markers : std::max(markersMax_, markers);
    ++frames_;
    markersTotal_ += static_cast<std::uint64_t>(std::max(markers, 0));
    const auto bucket = static_cast<std::size_t>(std::max(markers, 0));
    if (bucket >= markersHistogram_.size()) markersHistogram_.resize(bucket + 1, 0);
    ++markersHistogram_[bucket];
}

void RunStats::setWallTime(std::int64_t startNs, std::int64_t endNs) {
    startNs_ = startNs;
    endNs_ = endNs;
}

double RunStats::fps() const {
    const double seconds = static_cast<double>(endNs_ - startNs_) * 1e-9;
    return seconds > 0 ? static_cast<double>(frames()) / seconds : 0.0;
}

Percentiles RunStats::stagePercentiles(Stage stage) const {
    const StageSamples& s = stages_[static_cast<int>(stage)];
    return percentiles(s, 0, s.maxNs);
}

Percentiles RunStats::stagePercentilesSince(Stage stage, std::uint64_t since) const {
    return percentiles(stages_[static_cast<int>(stage)], since, -1);
}

Percentiles RunStats::percentiles(const StageSamples& s, std::uint64_t since,
                                  std::int64_t maxNs) const {
    const std::uint64_t first =
        std::max<std::uint64_t>(since, s.recorded > s.ring.size() ? s.recorded - s.ring.size() : 0);
    Percentiles p;
    if (first >= s.recorded) return p;
    std::vector<std::int64_t> sorted;
    sorted.reserve(static_cast<std::size_t>(s.recorded - first));
    for (std::uint64_t i = first; i < s.recorded; ++i) sorted.push_back(s.ring[i % s.ring.size()]);
    std::sort(sorted.begin(), sorted.end());
    // Nearest-rank percentiles: a reported value is one that was measured.
    auto rank = [&](double q) {
        const auto index = static_cast<std::size_t>(std::ceil(q * sorted.size()));
        return sorted[std::clamp<std::size_t>(index, 1, sorted.size()) - 1] * 1e-6;
    };
    p.p50Ms = rank(0.50);
    p.p95Ms = rank(0.95);
    p.p99Ms = rank(0.99);
    p.maxMs = static_cast<double>(maxNs >= 0 ? maxNs : sorted.back()) * 1e-6;
    p.present = true;
    return p;
}

double RunStats::meanMarkersPerFrame() const {
    if (frames_ == 0) return 0;
    return static_cast<double>(markersTotal_) / static_cast<double>(frames_);
}

std::string RunStats::toJson() const {
    nlohmann::ordered_json j;
    auto round3 = [](double v) { return std::round(v * 1000.0) / 1000.0; };
    j["frames"] = frames();
    j["fps"] = round3(fps());
    j["wall_s"] = round3(static_cast<double>(endNs_ - startNs_) * 1e-9);
    j["capture"] = {{"dropped", capture_.dropped}, {"stalls", capture_.stalls}};
    nlohmann::ordered_json stages = nlohmann::ordered_json::object();
    for (int s = 0; s < kStageCount; ++s) {
        const Percentiles p = stagePercentiles(static_cast<Stage>(s));
        if (!p.present) continue;
        stages[std::string(stageName(static_cast<Stage>(s)))] = {
            {"p50_ms", round3(p.p50Ms)}, {"p95_ms", round3(p.p95Ms)}, {"max_ms", round3(p.maxMs)}};
    }
    j["stages"] = stages;
    nlohmann::ordered_json hist = nlohmann::ordered_json::object();
    for (std::size_t markers = 0; markers < markersHistogram_.size(); ++markers) {
        if (markersHistogram_[markers] != 0)
            hist[std::to_string(markers)] = markersHistogram_[markers];
    }
    j["markers_per_frame"] = {{"mean", round3(meanMarkersPerFrame())},
                              {"min", markersMin_},
                              {"max", markersMax_},
                              {"histogram", hist}};
    return j.dump(2) + "\n";
}

void RunStats::writeJson(const std::filesystem::path& file) const {
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
    const std::filesystem::path tmp = file.string() + ".partial";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << toJson();
        out.flush();
        if (!out) throw Error::inFile(tmp, "cannot write statistics");
    }
    std::filesystem::rename(tmp, file);
}

std::string RunStats::toTable() const {
    std::string table;
    char line[160];
    std::snprintf(line, sizeof line, "frames %llu, %.1f fps, %.2f markers/frame\n",
                  static_cast<unsigned long long>(frames()), fps(), meanMarkersPerFrame());
    table += line;
    if (capture_.dropped != 0 || capture_.stalls != 0) {
        std::snprintf(line, sizeof line, "capture: %llu frames dropped, %llu stalls\n",
                      static_cast<unsigned long long>(capture_.dropped),
                      static_cast<unsigned long long>(capture_.stalls));
        table += line;
    }
    table += "stage                p50 ms   p95 ms   max ms\n";
    for (int s = 0; s < kStageCount; ++s) {
        const Percentiles p = stagePercentiles(static_cast<Stage>(s));
        if (!p.present) continue;
        std::snprintf(line, sizeof line, "%-19s %7.2f  %7.2f  %7.2f\n",
                      std::string(stageName(static_cast<Stage>(s))).c_str(), p.p50Ms, p.p95Ms,
                      p.maxMs);
        table += line;
    }
    return table;
}

}  // namespace marq::app
