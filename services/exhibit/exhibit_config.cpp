#include "exhibit_config.h"

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <set>

#include "marq/base/error.h"
#include "marq/base/yaml_reader.h"

namespace marq::exhibit {
namespace {

void needLine(const YamlReader& yaml, const YAML::Node& node, const hal::BoardFile& board,
              const std::string& line, hal::LineDirection direction) {
    for (const auto& l : board.lines) {
        if (l.name != line) continue;
        if (l.direction != direction)
            yaml.fail(node, "board line '" + line + "' is an " +
                                (l.direction == hal::LineDirection::Input ? "input" : "output") +
                                ", this needs an " +
                                (direction == hal::LineDirection::Input ? "input" : "output"));
        return;
    }
    std::string known;
    for (const auto& l : board.lines) known += (known.empty() ? "" : ", ") + l.name;
    yaml.fail(node, "board " + board.name + " has no line '" + line + "' (lines: " + known + ")");
}

ExhibitSpec loadExhibit(const YamlReader& yaml, const std::string& id, const YAML::Node& n,
                        const hal::BoardFile& board) {
    ExhibitSpec e;
    e.id = id;
    const std::string where = "exhibit '" + id + "'";
    yaml.onlyKeys(n, where, {"name", "switch", "mode_output", "active_modes"});
    e.name = n["name"] ? yaml.scalar<std::string>(n["name"], "name", "a string") : id;
    const YAML::Node switchNode = yaml.required(n, "switch", where);
    e.switchLine = yaml.scalar<std::string>(switchNode, "switch", "a board input");
    needLine(yaml, switchNode, board, e.switchLine, hal::LineDirection::Input);
    if (const YAML::Node mode = n["mode_output"]) {
        e.modeLine = yaml.scalar<std::string>(mode, "mode_output", "a board output");
        needLine(yaml, mode, board, e.modeLine, hal::LineDirection::Output);
    }
    if (const YAML::Node modes = n["active_modes"]) {
        e.activeModes = yaml.strings(modes, "active_modes");
        if (e.activeModes.empty())
            yaml.fail(modes, where + ": active_modes must list at least one mode");
    }
    return e;
}

void loadStateSection(const YamlReader& yaml, const YAML::Node& state, ExhibitConfig& c) {
    yaml.onlyKeys(state, "state", {"enabled", "device", "group", "timeout_ms"});
    if (state["enabled"])
        c.network = yaml.scalar<bool>(state["enabled"], "state.enabled", "true or false");
#if MARQ_WITH_DDS
    NetworkOptions& o = c.networkOptions;
    if (state["device"])
        o.device = yaml.scalar<std::string>(state["device"], "state.device", "a string");
    if (state["group"])
        o.group = yaml.scalar<std::string>(state["group"], "state.group", "a string");
    if (const YAML::Node timeout = state["timeout_ms"]) {
        // The unit's watchdog is 5 s: a reply may not take most of it.
        o.timeout = std::chrono::milliseconds(yaml.integer(timeout, "state.timeout_ms", 100, 4000));
    }
#else
    if (c.network)
        yaml.fail(state["enabled"],
                  "state.enabled: this build has no DDS (configure with MARQ_WITH_DDS=ON and "
                  "cyclonedds-dev)");
#endif
}

}  // namespace

ExhibitConfig loadExhibitConfig(const std::filesystem::path& file) {
    const YamlReader yaml(file);
    const YAML::Node root = yaml.load();
    if (!root.IsMap()) throw Error::inFile(file, "the configuration must be a mapping");
    yaml.onlyKeys(root, "the configuration",
                  {"board", "state_directory", "status_lamp", "exhibits", "state", "dds"});
    ExhibitConfig c;
    c.file = file;
    c.board =
        hal::loadBoardFile(yaml.path(yaml.required(root, "board", "the configuration"), "board"));
    if (root["state_directory"]) {
        c.stateDirectory =
            yaml.scalar<std::string>(root["state_directory"], "state_directory", "a path");
    } else if (const char* dir = std::getenv("STATE_DIRECTORY")) {
        c.stateDirectory = dir;  // systemd's StateDirectory=
    } else {
        yaml.fail(root, "no 'state_directory' and no $STATE_DIRECTORY (systemd StateDirectory=)");
    }
    if (const YAML::Node lamp = root["status_lamp"]) {
        c.statusLamp = yaml.scalar<std::string>(lamp, "status_lamp", "a board output");
        needLine(yaml, lamp, c.board, c.statusLamp, hal::LineDirection::Output);
    }
    const YAML::Node exhibits = root["exhibits"];
    if (!exhibits || !exhibits.IsMap() || exhibits.size() == 0)
        yaml.fail(exhibits ? exhibits : root, "'exhibits' must map exhibit ids to their lines");
    std::set<std::string> seenIds;
    std::set<std::string> usedLines;
    for (const auto& entry : exhibits) {
        const std::string id = yaml.scalar<std::string>(entry.first, "exhibit id", "a name");
        if (!seenIds.insert(id).second)
            yaml.fail(entry.first, "exhibit '" + id + "' appears twice");
        ExhibitSpec e = loadExhibit(yaml, id, entry.second, c.board);
        for (const auto& line : {e.switchLine, e.modeLine}) {
            if (!line.empty() && !usedLines.insert(line).second)
                yaml.fail(entry.second, "exhibit '" + id + "': line '" + line + "' is used twice");
        }
        c.exhibits.push_back(std::move(e));
    }
    if (const YAML::Node state = root["state"]) loadStateSection(yaml, state, c);
#if MARQ_WITH_DDS
    // The same `dds:` section marq-stated and `marq state` read.
    c.transport = net::loadTransportConfig(file);
#endif
    return c;
}

}  // namespace marq::exhibit
