#include "bench_common.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>

namespace marq::app {
namespace {

std::string cpuModel() {
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line;
    // x86 names the CPU in "model name"; arm64 kernels only give "CPU part".
    for (const char* key : {"model name", "Model", "CPU part"}) {
        cpuinfo.clear();
        cpuinfo.seekg(0);
        while (std::getline(cpuinfo, line)) {
            if (line.rfind(key, 0) != 0) continue;
            const auto colon = line.find(':');
            if (colon != std::string::npos)
                return line.substr(line.find_first_not_of(" \t", colon + 1));
        }
    }
    return "unknown CPU";
}

}  // namespace

std::string benchHeader(const char* subject, int argc, char** argv) {
    std::string header = std::string("# marq bench ") + subject;
    for (int i = 0; i < argc; ++i) header += std::string(" ") + argv[i];
    utsname uts{};
    uname(&uts);
    char date[32] = "";
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    header += "\n# machine: " + cpuModel() + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) +
              " cores, " + uts.sysname + " " + uts.release + " " + uts.machine + ", " + date + "\n";
    return header;
}

double percentileOf(std::vector<double>& samples, double q) {
    if (samples.empty()) return 0;
    std::sort(samples.begin(), samples.end());
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
    return samples[std::clamp<std::size_t>(rank, 1, samples.size()) - 1];
}

}  // namespace marq::app
