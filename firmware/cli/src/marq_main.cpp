// marq: the engineer's tool — replay recorded video through the device
// pipeline, track markers in images, render synthetic test videos.

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace {

constexpr const char* kUsage =
    "usage: marq COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  replay   run the device pipeline on recorded video (default: the built-in demo)\n"
    "  track    detect markers in PGM images or Y4M videos, print JSON lines\n"
    "  synth    render a Y4M video of a marker board with ground truth\n"
    "  record   record frames from a video or a camera, bit-exact (raw) or as Y4M\n"
    "  bench    measure a subsystem and print a table (capture, ...)\n"
    "  state    query, change and watch the shared game state (marq-stated)\n"
    "  gpio     GPIO lines: list, get, set, watch, safe (board files, libgpiod)\n"
    "  input    show the UI actions of the board's keys and touch screen\n"
    "\n"
    "'marq COMMAND --help' describes each command. MARQ_LOG_LEVEL=debug|info|notice|\n"
    "warning|error sets how much is logged to stderr (default notice).\n";

}  // namespace

int main(int argc, char** argv) {
    marq::setLogProgramName("marq");
    if (argc < 2) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    const std::string command = argv[1];
    if (command == "--help" || command == "-h" || command == "help") {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (command == "--version") {
        std::puts("marq " MARQ_VERSION);
        return 0;
    }
    try {
        if (command == "replay") return marq::app::commandReplay(argc - 2, argv + 2);
        if (command == "track") return marq::app::commandTrack(argc - 2, argv + 2);
        if (command == "synth") return marq::app::commandSynth(argc - 2, argv + 2);
        if (command == "record") return marq::app::commandRecord(argc - 2, argv + 2);
        if (command == "bench") return marq::app::commandBench(argc - 2, argv + 2);
        if (command == "state") return marq::app::commandState(argc - 2, argv + 2);
        if (command == "gpio") return marq::app::commandGpio(argc - 2, argv + 2);
        if (command == "input") return marq::app::commandInput(argc - 2, argv + 2);
        MARQ_LOG(Error) << "unknown command '" << command << "' (see 'marq --help')";
        return 2;
    } catch (const marq::Error& e) {
        MARQ_LOG(Error) << e.what();
        return 1;
    } catch (const std::exception& e) {
        MARQ_LOG(Error) << "unexpected failure: " << e.what();
        return 1;
    }
}
