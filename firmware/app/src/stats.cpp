#include "marq/app/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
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

RunStats::RunStats(std::size_t expectedFrames) {
    for (auto& samples : stageNs_) samples.reserve(expectedFrames);
    markersPerFrame_.reserve(expectedFrames);
}

void RunStats::recordStage(Stage stage, std::int64_t durationNs) {
    stageNs_[static_cast<int>(stage)].push_back(durationNs);
}

void RunStats::recordFrame(int markers) { markersPerFrame_.push_back(markers); }

void RunStats::setWallTime(std::int64_t startNs, std::int64_t endNs) {
    startNs_ = startNs;
    endNs_ = endNs;
}

double RunStats::fps() const {
    const double seconds = static_cast<double>(endNs_ - startNs_) * 1e-9;
    return seconds > 0 ? static_cast<double>(frames()) / seconds : 0.0;
}

Percentiles RunStats::stagePercentiles(Stage stage) const {
    std::vector<std::int64_t> sorted = stageNs_[static_cast<int>(stage)];
    Percentiles p;
    if (sorted.empty()) return p;
    std::sort(sorted.begin(), sorted.end());
    // Nearest-rank percentiles: a reported value is one that was measured.
    auto rank = [&](double q) {
        const auto index = static_cast<std::size_t>(std::ceil(q * sorted.size()));
        return sorted[std::clamp<std::size_t>(index, 1, sorted.size()) - 1] * 1e-6;
    };
    p.p50Ms = rank(0.50);
    p.p95Ms = rank(0.95);
    p.maxMs = sorted.back() * 1e-6;
    p.present = true;
    return p;
}

double RunStats::meanMarkersPerFrame() const {
    if (markersPerFrame_.empty()) return 0;
    double sum = 0;
    for (int m : markersPerFrame_) sum += m;
    return sum / static_cast<double>(markersPerFrame_.size());
}

std::string RunStats::toJson() const {
    nlohmann::ordered_json j;
    auto round3 = [](double v) { return std::round(v * 1000.0) / 1000.0; };
    j["frames"] = frames();
    j["fps"] = round3(fps());
    j["wall_s"] = round3(static_cast<double>(endNs_ - startNs_) * 1e-9);
    nlohmann::ordered_json stages = nlohmann::ordered_json::object();
    for (int s = 0; s < kStageCount; ++s) {
        const Percentiles p = stagePercentiles(static_cast<Stage>(s));
        if (!p.present) continue;
        stages[std::string(stageName(static_cast<Stage>(s)))] = {
            {"p50_ms", round3(p.p50Ms)}, {"p95_ms", round3(p.p95Ms)}, {"max_ms", round3(p.maxMs)}};
    }
    j["stages"] = stages;
    std::map<int, int> histogram;
    for (int m : markersPerFrame_) ++histogram[m];
    nlohmann::ordered_json hist = nlohmann::ordered_json::object();
    for (auto [markers, count] : histogram) hist[std::to_string(markers)] = count;
    j["markers_per_frame"] = {
        {"mean", round3(meanMarkersPerFrame())},
        {"min", markersPerFrame_.empty()
                    ? 0
                    : *std::min_element(markersPerFrame_.begin(), markersPerFrame_.end())},
        {"max", markersPerFrame_.empty()
                    ? 0
                    : *std::max_element(markersPerFrame_.begin(), markersPerFrame_.end())},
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
