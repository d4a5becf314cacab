#pragma once
// Shared by the `marq bench` subjects: the table header every benchmark
// prints (the command that produced it and the machine it ran on) and
// nearest-rank percentiles of measured durations.

#include <cstdint>
#include <string>
#include <vector>

namespace marq::app {

/// "# marq bench SUBJECT ARGS...\n# machine: CPU model, N cores, kernel, date\n".
std::string benchHeader(const char* subject, int argc, char** argv);

/// Nearest-rank percentile (q in 0..1) of `samples`, which it sorts; 0 when empty.
double percentileOf(std::vector<double>& samples, double q);

}  // namespace marq::app
