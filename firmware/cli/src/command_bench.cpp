// `marq bench SUBJECT`: measurements that print a table. Each subject lives in
// its own bench_<subject>.cpp and registers one row in kSubjects.

#include <cstdio>
#include <cstring>
#include <string>

#include "commands.h"
#include "marq/base/error.h"

namespace marq::app {
namespace {

struct BenchSubject {
    const char* name;
    const char* summary;
    int (*run)(int argc, char** argv);
};

constexpr BenchSubject kSubjects[] = {
    {"capture", "frame source throughput and per-frame cost, replay and V4L2", benchCapture},
    {"state", "shared-state server: CPU, notification latency, lost updates", benchState},
    {"gfx", "ms per frame of the compositor backends (thesis table 6.3 ladder)", benchGfx},
    {"track", "marq tracker vs libapriltag: recall, false positives, corner RMSE, ms", benchTrack},
    {"pose", "pose stage: undistortion table, board pose, One Euro jitter, RGB luma", benchPose},
};

void printUsage(std::FILE* to) {
    std::fputs(
        "usage: marq bench SUBJECT [options]\n"
        "\n"
        "Runs a measurement and prints a table headed by the command and the machine.\n"
        "\n"
        "subjects:\n",
        to);
    for (const auto& subject : kSubjects)
        std::fprintf(to, "  %-9s %s\n", subject.name, subject.summary);
    std::fputs("\n'marq bench SUBJECT --help' describes each subject's options.\n", to);
}

}  // namespace

int commandBench(int argc, char** argv) {
    if (argc < 1) {
        printUsage(stderr);
        return 2;
    }
    const std::string subject = argv[0];
    if (subject == "--help" || subject == "-h") {
        printUsage(stdout);
        return 0;
    }
    for (const auto& candidate : kSubjects)
        if (subject == candidate.name) return candidate.run(argc - 1, argv + 1);
    std::string known;
    for (const auto& candidate : kSubjects)
        known += std::string(known.empty() ? "" : ", ") + candidate.name;
    throw Error("marq bench: unknown subject '" + subject + "' (known: " + known + ")");
}

}  // namespace marq::app
