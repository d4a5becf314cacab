#pragma once
// Private: checked access to the YAML configuration of the state server and
// its clients; every error names the file, the line and the key.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "marq/base/error.h"

namespace marq::net::detail {

class YamlReader {
public:
    explicit YamlReader(std::filesystem::path file) : file_(std::move(file)) {}

    /// The document; a missing file is an error, an empty one a null node.
    YAML::Node load() const {
        try {
            return YAML::LoadFile(file_.string());
        } catch (const YAML::BadFile&) {
            throw Error::inFile(file_, "cannot open configuration file");
        } catch (const YAML::ParserException& e) {
            throw Error::atLine(file_, e.mark.line + 1, "YAML syntax error: " + e.msg);
        }
    }

    [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
        const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
        throw Error::atLine(file_, line, message);
    }

    void onlyKeys(const YAML::Node& map, const std::string& where,
                  const std::set<std::string>& known) const {
        if (!map.IsMap()) fail(map, "'" + where + "' must be a mapping");
        for (const auto& entry : map) {
            const std::string key = entry.first.as<std::string>();
            if (known.count(key) == 0) {
                std::string list;
                for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
                fail(entry.first,
                     "unknown key '" + key + "' in " + where + " (known: " + list + ")");
            }
        }
    }

    template <typename T>
    T scalar(const YAML::Node& node, const std::string& key, const std::string& expected) const {
        try {
            return node.as<T>();
        } catch (const YAML::Exception&) {
            fail(node, "'" + key + "' must be " + expected);
        }
    }

    long integer(const YAML::Node& node, const std::string& key, long min, long max) const {
        const long v = scalar<long>(node, key, "an integer");
        if (v < min || v > max) {
            fail(node, "'" + key + "' must be between " + std::to_string(min) + " and " +
                           std::to_string(max) + ", got " + std::to_string(v));
        }
        return v;
    }

    std::vector<std::string> strings(const YAML::Node& node, const std::string& key) const {
        if (!node.IsSequence()) fail(node, "'" + key + "' must be a list of strings");
        std::vector<std::string> out;
        for (const auto& item : node) out.push_back(scalar<std::string>(item, key, "a string"));
        return out;
    }

    /// Relative paths are relative to the configuration file.
    std::filesystem::path path(const YAML::Node& node, const std::string& key) const {
        const std::filesystem::path p = scalar<std::string>(node, key, "a path");
        return p.is_absolute() ? p : file_.parent_path() / p;
    }

    const std::filesystem::path& file() const { return file_; }

private:
    std::filesystem::path file_;
};

}  // namespace marq::net::detail

namespace marq::net {
struct TransportConfig;
namespace detail {
/// The `dds:` mapping (transport.cpp).
TransportConfig parseTransport(const YamlReader& reader, const YAML::Node& dds);
}  // namespace detail
}  // namespace marq::net
