#pragma once
/// \file
/// The built-in demo video: a synthetic 640x480, 150-frame recording of the
/// demo board (seed 2026, sensor noise, vignetting), rendered once into the
/// cache directory with its ground truth and calibration beside it. `marq
/// replay` without a video, `marq synth --demo` and `source.type: demo`
/// (marqd, docs/config.md) use it.
///
/// Thread: any; two processes asking at once render it once (a lock file
/// beside the video). Allocation: rendering allocates; a second call only
/// checks that the files are there.

#include <filesystem>
#include <functional>

namespace marq::synth {

/// $MARQ_DEMO_DIR, else $XDG_CACHE_HOME/marq, else ~/.cache/marq, else the
/// temporary directory's marq/.
std::filesystem::path demoDirectory();

/// The demo video's path, rendered first when it or its ground truth or
/// calibration is missing (about 14 s of CPU on a desktop core). The
/// calibration is synthOutputsFor(video).calibration. `progress(done,
/// total)` is called per rendered frame. Throws marq::Error when the cache
/// cannot be written.
std::filesystem::path ensureDemoVideo(const std::function<void(int, int)>& progress = {});

/// Edge of the demo board's markers (black square), metres.
double demoMarkerSizeM();

}  // namespace marq::synth
