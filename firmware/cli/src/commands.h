#pragma once
// The subcommands of the `marq` program (private to it).

#include <filesystem>

namespace marq::app {

int commandReplay(int argc, char** argv);
int commandTrack(int argc, char** argv);
int commandSynth(int argc, char** argv);
int commandRecord(int argc, char** argv);
int commandBench(int argc, char** argv);
int commandState(int argc, char** argv);
int commandTelemetry(int argc, char** argv);
int commandTelemetry(int argc, char** argv);
int commandGpio(int argc, char** argv);
int commandInput(int argc, char** argv);
int commandCameras(int argc, char** argv);

// `marq bench` subjects (bench_<subject>.cpp), dispatched by command_bench.cpp.
int benchCapture(int argc, char** argv);
int benchState(int argc, char** argv);
int benchGfx(int argc, char** argv);
int benchTrack(int argc, char** argv);
int benchPose(int argc, char** argv);

/// The embedded default input: a synthetic video rendered on first use into
/// the cache directory ($MARQ_DEMO_DIR, else $XDG_CACHE_HOME/marq, else
/// ~/.cache/marq). Returns the video path; its calibration sits beside it.
std::filesystem::path ensureDemoVideo();
/// Marker size of the demo board, metres.
double demoMarkerSizeM();

}  // namespace marq::app
