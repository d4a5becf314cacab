// `marq bench SUBJECT`: measurements that print a table. Each subject lives in
// its own bench_<subject>.cpp and registers one row in kSubjects.

#include "commands.h"
#include "marq/base/command_line.h"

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
    {"gateway", "handheld-gateway links: round trips, throughput, roams, resume", benchGateway},
    {"game", "hotspot engine, 2,000 instances: load, dispatch, memory, snapshots", benchGame},
};

}  // namespace

int commandBench(int argc, char** argv) {
    ArgParser args("marq bench",
                   "Runs a measurement and prints a table headed by the command and the machine.");
    for (const auto& subject : kSubjects) args.command(subject.name, subject.summary);
    if (!args.parse(argc, argv)) return kExitOk;
    for (const auto& subject : kSubjects)
        if (args.command() == subject.name)
            return subject.run(args.commandArgc(), args.commandArgv());
    return kExitUsage;  // parse() accepts only the subjects above
}

}  // namespace marq::app
