#pragma once
// marq-exhibitd's configuration file (docs/exhibit.md):
//
//   board: /usr/share/marq/boards/raspberry-pi-4.yaml   # relative to this file, or absolute
//   state_directory: /var/lib/marq/exhibit               # default: $STATE_DIRECTORY
//   status_lamp: status_lamp                             # optional output, active while running
//   exhibits:
//     morse:
//       name: Morse station
//       switch: exhibit1_switch
//       mode_output: exhibit1_mode
//       active_modes: [free, input]                      # default [free]
//   state:                                               # the museum's state server (optional)
//     enabled: true                                      # default false: local store only
//     device: exhibit-hall2                              # session name; default <hostname>-exhibit
//     group: exhibits                                    # interest group (DDS partition)
//     timeout_ms: 2000                                   # a change waits this long, then offline
//   dds: ...                                             # as marq-stated's (docs/marq-stated.md)

#include <filesystem>
#include <string>
#include <vector>

#include "exhibit_controller.h"
#include "marq/hal/board.h"
#if MARQ_WITH_DDS
#include "marq/net/state_transport.h"
#include "network_game_state.h"
#endif

namespace marq::exhibit {

struct ExhibitConfig {
    std::filesystem::path file;
    hal::BoardFile board;
    std::filesystem::path stateDirectory;
    std::string statusLamp;
    std::vector<ExhibitSpec> exhibits;
    /// state.enabled: join the state server (needs a build with DDS).
    bool network = false;
#if MARQ_WITH_DDS
    NetworkOptions networkOptions;
    net::TransportConfig transport;  ///< the file's `dds:` section
#endif
};

/// Throws marq::Error "FILE:LINE: reason", also for lines the board lacks
/// or of the wrong direction.
ExhibitConfig loadExhibitConfig(const std::filesystem::path& file);

}  // namespace marq::exhibit
