#include "exhibit_config.h"

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <set>

#include "marq/base/error.h"

namespace marq::exhibit {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const YAML::Node& node,
                       const std::string& message) {
    throw Error::atLine(file, node.Mark().line >= 0 ? node.Mark().line + 1 : 0, message);
}

std::string text(const std::filesystem::path& file, const YAML::Node& node,
                 const std::string& key) {
    if (!node.IsScalar()) fail(file, node, "'" + key + "' must be a string");
    return node.as<std::string>();
}

void onlyKeys(const std::filesystem::path& file, const YAML::Node& map, const std::string& where,
              const std::set<std::string>& known) {
    if (!map.IsMap()) fail(file, map, where + " must be a mapping");
    for (const auto& entry : map) {
        const auto key = entry.first.as<std::string>();
        if (!known.count(key)) {
            std::string list;
            for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
            fail(file, entry.first,
                 "unknown key '" + key + "' in " + where + " (known: " + list + ")");
        }
    }
}

void needLine(const std::filesystem::path& file, const YAML::Node& node,
              const hal::BoardFile& board, const std::string& line, hal::LineDirection direction) {
    for (const auto& l : board.lines) {
        if (l.name != line) continue;
        if (l.direction != direction)
            fail(file, node,
                 "board line '" + line + "' is an " +
                     (l.direction == hal::LineDirection::Input ? "input" : "output") +
                     ", this needs an " +
                     (direction == hal::LineDirection::Input ? "input" : "output"));
        return;
    }
    std::string known;
    for (const auto& l : board.lines) known += (known.empty() ? "" : ", ") + l.name;
    fail(file, node, "board " + board.name + " has no line '" + line + "' (lines: " + known + ")");
}

}  // namespace

ExhibitConfig loadExhibitConfig(const std::filesystem::path& file) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(file.string());
    } catch (const YAML::BadFile&) {
        throw Error::inFile(file, "cannot open configuration file");
    } catch (const YAML::ParserException& e) {
        throw Error::atLine(file, e.mark.line + 1, "YAML syntax error: " + e.msg);
    }
    if (!root.IsMap()) throw Error::inFile(file, "the configuration must be a mapping");
    onlyKeys(file, root, "the configuration",
             {"board", "state_directory", "status_lamp", "exhibits", "state", "dds"});
    ExhibitConfig c;
    c.file = file;
    if (!root["board"]) fail(file, root, "the configuration needs 'board' (a board file)");
    std::filesystem::path boardPath = text(file, root["board"], "board");
    if (boardPath.is_relative()) boardPath = file.parent_path() / boardPath;
    c.board = hal::loadBoardFile(boardPath);
    if (root["state_directory"]) {
        c.stateDirectory = text(file, root["state_directory"], "state_directory");
    } else if (const char* dir = std::getenv("STATE_DIRECTORY")) {
        c.stateDirectory = dir;  // systemd's StateDirectory=
    } else {
        fail(file, root, "no 'state_directory' and no $STATE_DIRECTORY (systemd StateDirectory=)");
    }
    if (root["status_lamp"]) {
        c.statusLamp = text(file, root["status_lamp"], "status_lamp");
        needLine(file, root["status_lamp"], c.board, c.statusLamp, hal::LineDirection::Output);
    }
    const YAML::Node exhibits = root["exhibits"];
    if (!exhibits || !exhibits.IsMap() || exhibits.size() == 0)
        fail(file, exhibits ? exhibits : root, "'exhibits' must map exhibit ids to their lines");
    std::set<std::string> lines;
    for (const auto& entry : exhibits) {
        ExhibitSpec e;
        e.id = entry.first.as<std::string>();
        const YAML::Node n = entry.second;
        const std::string where = "exhibit '" + e.id + "'";
        onlyKeys(file, n, where, {"name", "switch", "mode_output", "active_modes"});
        e.name = n["name"] ? text(file, n["name"], "name") : e.id;
        if (!n["switch"]) fail(file, n, where + " needs 'switch' (a board input)");
        e.switchLine = text(file, n["switch"], "switch");
        needLine(file, n["switch"], c.board, e.switchLine, hal::LineDirection::Input);
        if (n["mode_output"]) {
            e.modeLine = text(file, n["mode_output"], "mode_output");
            needLine(file, n["mode_output"], c.board, e.modeLine, hal::LineDirection::Output);
        }
        for (const auto& l : {e.switchLine, e.modeLine}) {
            if (!l.empty() && !lines.insert(l).second)
                fail(file, n, where + ": line '" + l + "' is used twice");
        }
        if (const YAML::Node modes = n["active_modes"]) {
            if (!modes.IsSequence() || modes.size() == 0)
                fail(file, modes, where + ": active_modes must be a list of mode names");
            e.activeModes.clear();
            for (const auto& m : modes) e.activeModes.push_back(text(file, m, "active_modes"));
        }
        c.exhibits.push_back(std::move(e));
    }
    if (const YAML::Node state = root["state"]) {
        onlyKeys(file, state, "state", {"enabled", "device", "group", "timeout_ms"});
        const auto flag = [&](const YAML::Node& n, const std::string& key) {
            try {
                return n.as<bool>();
            } catch (const YAML::Exception&) {
                fail(file, n, "'" + key + "' must be true or false");
            }
        };
        if (state["enabled"]) c.network = flag(state["enabled"], "state.enabled");
#if MARQ_WITH_DDS
        NetworkOptions& o = c.networkOptions;
        if (state["device"]) o.device = text(file, state["device"], "state.device");
        if (state["group"]) o.group = text(file, state["group"], "state.group");
        if (state["timeout_ms"]) {
            long ms = 0;
            try {
                ms = state["timeout_ms"].as<long>();
            } catch (const YAML::Exception&) {
                fail(file, state["timeout_ms"], "'state.timeout_ms' must be an integer");
            }
            if (ms < 100 || ms > 4000)
                fail(file, state["timeout_ms"],
                     "'state.timeout_ms' must be 100..4000 (the unit's watchdog is 5 s)");
            o.timeout = std::chrono::milliseconds(ms);
        }
#else
        if (c.network)
            fail(file, state["enabled"],
                 "state.enabled: this build has no DDS (configure with MARQ_WITH_DDS=ON and "
                 "cyclonedds-dev)");
#endif
    }
#if MARQ_WITH_DDS
    // The same `dds:` section marq-stated and `marq state` read.
    c.transport = net::loadTransportConfig(file);
#endif
    return c;
}

}  // namespace marq::exhibit
