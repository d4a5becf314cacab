#include "gamed_config.h"

#include <yaml-cpp/yaml.h>

#include "marq/base/error.h"
#include "marq/base/yaml_reader.h"

namespace marq::gamed {

GamedConfig loadGamedConfig(const std::filesystem::path& file) {
    const YamlReader yaml(file);
    const YAML::Node root = yaml.load();
    if (!root.IsMap()) throw Error::inFile(file, "the configuration must be a mapping");
    yaml.onlyKeys(root, "the configuration", {"charts", "state", "dds"});
    GamedConfig c;
    c.file = file;
    if (root["charts"]) c.charts = yaml.path(root["charts"], "charts");
    if (const YAML::Node state = root["state"]) {
        yaml.onlyKeys(state, "state", {"session", "group", "timeout_ms", "start_wait_ms"});
        if (state["session"])
            c.session = yaml.scalar<std::string>(state["session"], "state.session", "a string");
        if (state["group"])
            c.group = yaml.scalar<std::string>(state["group"], "state.group", "a string");
        if (state["timeout_ms"])
            c.timeout = std::chrono::milliseconds(
                yaml.integer(state["timeout_ms"], "state.timeout_ms", 100, 60000));
        if (state["start_wait_ms"])
            c.startWait = std::chrono::milliseconds(
                yaml.integer(state["start_wait_ms"], "state.start_wait_ms", 0, 600000));
    }
    c.transport = net::loadTransportConfig(file);
    return c;
}

}  // namespace marq::gamed
