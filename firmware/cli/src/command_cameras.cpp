// marq cameras: the cameras this machine has, as source.type auto and the
// camera sources see them (capture/camera_list.h).

#include <algorithm>
#include <cstdio>
#include <string>

#include "commands.h"
#include "marq/base/command_line.h"
#include "marq/capture/camera_list.h"
#include "marq/capture/frame.h"
#include "marq/capture/source_factory.h"

namespace marq::app {
namespace {

std::string joined(const std::vector<std::string>& items, const char* separator) {
    std::string out;
    for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
    return out;
}

void printMode(const capture::CameraMode& mode) {
    std::string line = mode.range.empty()
                           ? std::to_string(mode.width) + "x" + std::to_string(mode.height)
                           : mode.range;
    if (!mode.rates.empty()) line += ": " + joined(mode.rates, ", ") + " fps";
    std::printf("      %s\n", line.c_str());
}

void printCamera(const capture::CameraInfo& camera) {
    std::printf("%s %s: %s\n", std::string(capture::sourceKindName(camera.kind)).c_str(),
                camera.id.c_str(), camera.card.empty() ? "?" : camera.card.c_str());
    if (!camera.driver.empty())
        std::printf("  driver %s%s%s\n", camera.driver.c_str(), camera.bus.empty() ? "" : ", bus ",
                    camera.bus.c_str());
    if (!camera.capabilities.empty())
        std::printf("  capabilities: %s\n", joined(camera.capabilities, " ").c_str());
    std::printf("  can stream: %s\n",
                camera.canStream ? "yes" : ("no (" + camera.problem + ")").c_str());
    for (const capture::CameraFormat& f : camera.formats) {
        std::string line = f.name;
        if (!f.description.empty()) line += " '" + f.description + "'";
        line += f.readAs ? " (marq reads it as " + std::string(pixelFormatName(*f.readAs)) + ")"
                         : " (not read by marq)";
        std::printf("    %s\n", line.c_str());
        for (const capture::CameraMode& m : f.modes) printMode(m);
    }
}

}  // namespace

int commandCameras(int argc, char** argv) {
    ArgParser args("marq cameras",
                   "Lists the cameras: V4L2 video capture nodes (/dev/video*) and, in builds\n"
                   "with libcamera, libcamera's cameras, with driver, card, bus, capabilities,\n"
                   "formats, frame sizes and frame rates. Opens each device briefly; starts\n"
                   "no stream. source.type auto takes the first that can stream.");
    if (!args.parse(argc, argv)) return kExitOk;
    const std::vector<capture::CameraInfo> cameras = capture::listCameras();
    if (cameras.empty()) {
        const auto kinds = capture::availableSourceKinds();
        const bool libcamera =
            std::find(kinds.begin(), kinds.end(), capture::SourceKind::Libcamera) != kinds.end();
        std::printf("no cameras (no V4L2 video capture node in /dev%s)\n",
                    libcamera ? ", none through libcamera" : "");
        return kExitOk;
    }
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        if (i > 0) std::fputs("\n", stdout);
        printCamera(cameras[i]);
    }
    return kExitOk;
}

}  // namespace marq::app
