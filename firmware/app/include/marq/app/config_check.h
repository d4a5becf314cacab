#pragma once
/// \file
/// `marqd --check FILE`: everything about a configuration that can be known
/// without a camera, a display or the network. The file is read as marqd
/// reads it (every key, range and type), then what it refers to is loaded:
/// the calibration, the tracker (its backend, template patterns and boards),
/// the scene and UI files, the input's board file; a recording must exist,
/// backends must be in this build. No device is opened, no DDS participant
/// made, the demo video is not rendered.
///
/// Thread: any. Allocation: yes (start-up only).

#include <filesystem>
#include <string>
#include <vector>

#include "marq/app/config.h"

namespace marq::app {

struct ConfigCheck {
    /// "FILE:LINE: what is wrong", one per problem, in file order; a file
    /// that does not read at all (syntax, a key, a value) has that one.
    std::vector<std::string> errors;
    /// What the file sets up, for the OK line: "source auto, tracker marq, compositor kms".
    std::string summary;
};

ConfigCheck checkPipelineConfig(const std::filesystem::path& file);

}  // namespace marq::app
