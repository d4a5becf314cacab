#pragma once
// Private: checked access to the YAML configuration of the state server and
// its clients; every error names the file, the line and the key.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "marq/base/yaml_reader.h"

namespace marq::net::detail {

using YamlReader = marq::YamlReader;

}  // namespace marq::net::detail

namespace marq::net {
struct TransportConfig;
namespace detail {
/// The `dds:` mapping (transport.cpp).
TransportConfig parseTransport(const YamlReader& reader, const YAML::Node& dds);
}  // namespace detail
}  // namespace marq::net
