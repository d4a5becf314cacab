#pragma once
// marq-exhibitd's configuration file (docs/exhibit.md):
//
//   board: /usr/share/marq/boards/raspberry-pi-4.yaml   # relative to this file, or absolute
//   state_directory: /var/lib/marq-exhibit               # default: $STATE_DIRECTORY
//   status_lamp: status_lamp                             # optional output, active while running
//   exhibits:
//     morse:
//       name: Morse station
//       switch: exhibit1_switch
//       mode_output: exhibit1_mode
//       active_modes: [free, input]                      # default [free]

#include <filesystem>
#include <string>
#include <vector>

#include "exhibit_controller.h"
#include "marq/hal/board.h"

namespace marq::exhibit {

struct ExhibitConfig {
    std::filesystem::path file;
    hal::BoardFile board;
    std::filesystem::path stateDirectory;
    std::string statusLamp;
    std::vector<ExhibitSpec> exhibits;
};

/// Throws marq::Error "FILE:LINE: reason", also for lines the board lacks
/// or of the wrong direction.
ExhibitConfig loadExhibitConfig(const std::filesystem::path& file);

}  // namespace marq::exhibit
