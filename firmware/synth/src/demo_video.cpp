#include "marq/synth/demo_video.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/synth/recorder.h"

namespace marq::synth {
namespace {

SynthOptions demoOptions() {
    SynthOptions options;  // 640x480, 150 frames at 30 fps, 4:2:0
    options.seed = 2026;
    options.effects.noiseSigma = 1.5;
    options.effects.vignetting = 0.15;
    return options;
}

}  // namespace

std::filesystem::path demoDirectory() {
    if (const char* dir = std::getenv("MARQ_DEMO_DIR"); dir && *dir) return dir;
    if (const char* cache = std::getenv("XDG_CACHE_HOME"); cache && *cache)
        return std::filesystem::path(cache) / "marq";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "marq";
    return std::filesystem::temp_directory_path() / "marq";
}

double demoMarkerSizeM() { return demoOptions().markerSizeM; }

std::filesystem::path ensureDemoVideo(const std::function<void(int, int)>& progress) {
    // The name carries a version: change it whenever demoOptions() changes.
    std::filesystem::path video = demoDirectory() / "demo-v1.y4m";
    const SynthOutputs outputs = synthOutputsFor(video);
    auto complete = [&] {
        // The recorder renames each file into place when it is whole, the
        // calibration last.
        return std::filesystem::exists(outputs.video) &&
               std::filesystem::exists(outputs.groundTruth) &&
               std::filesystem::exists(outputs.calibration);
    };
    if (complete()) return video;
    std::filesystem::create_directories(video.parent_path());
    // Two programs starting at once (tests, a service and a user) render it once.
    const std::filesystem::path lockPath = video.string() + ".lock";
    const int lock = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock < 0) throw Error::fromErrno("cannot create " + lockPath.string(), errno);
    ::flock(lock, LOCK_EX);
    try {
        if (!complete()) {
            MARQ_LOG(Notice) << "rendering the demo video into " << video.string() << " (once)";
            recordSynthetic(demoOptions(), video, progress);
        }
    } catch (...) {
        ::close(lock);
        throw;
    }
    ::close(lock);
    return video;
}

}  // namespace marq::synth
