#pragma once
/// \file
/// Checked access to a YAML configuration file: every error names the file,
/// the line and the key (marq::Error::atLine). Shared by the pipeline
/// configuration, the board files and the state server's configuration.
/// Header-only: a room that reads YAML links yaml-cpp itself.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <ios>
#include <set>
#include <string>
#include <vector>

#include "marq/base/error.h"

namespace marq {

class YamlReader {
public:
    explicit YamlReader(std::filesystem::path file) : file_(std::move(file)) {}

    /// The document; a missing file is an error, an empty one a null node.
    YAML::Node load() const {
        // A directory opens but fails on the first read (std::ios_base::failure
        // from yaml-cpp's stream, not a YAML::Exception).
        if (std::filesystem::is_directory(file_))
            throw Error::inFile(file_, "is a directory, not a configuration file");
        try {
            return YAML::LoadFile(file_.string());
        } catch (const YAML::BadFile&) {
            throw Error::inFile(file_, "cannot open configuration file");
        } catch (const std::ios_base::failure& e) {
            throw Error::inFile(file_, std::string("cannot read configuration file: ") + e.what());
        } catch (const YAML::ParserException& e) {
            throw Error::atLine(file_, e.mark.line + 1, "YAML syntax error: " + e.msg);
        }
    }

    [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
        const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
        throw Error::atLine(file_, line, message);
    }

    /// A mapping key as text. YAML also allows a list or a mapping as a key
    /// ("? [a, b]: 1"); no marq file has one, so that is an error here
    /// instead of yaml-cpp's BadConversion escaping the reader.
    std::string key(const YAML::Node& keyNode, const std::string& where) const {
        if (!keyNode.IsScalar()) fail(keyNode, "the keys of " + where + " must be names");
        return keyNode.Scalar();
    }

    /// `map` must be a mapping of known keys, each once.
    void onlyKeys(const YAML::Node& map, const std::string& where,
                  const std::set<std::string>& known) const {
        if (!map.IsMap()) fail(map, "'" + where + "' must be a mapping");
        std::set<std::string> seen;
        for (const auto& entry : map) {
            const std::string name = key(entry.first, where);
            if (!seen.insert(name).second)
                fail(entry.first, "'" + name + "' appears twice in " + where);
            if (known.count(name) == 0) {
                std::string list;
                for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
                fail(entry.first,
                     "unknown key '" + name + "' in " + where + " (known: " + list + ")");
            }
        }
    }

    YAML::Node required(const YAML::Node& map, const std::string& key,
                        const std::string& where) const {
        const YAML::Node n = map[key];
        if (!n) fail(map, where + " needs '" + key + "'");
        return n;
    }

    template <typename T>
    T scalar(const YAML::Node& node, const std::string& key, const std::string& expected) const {
        if (!node.IsScalar()) fail(node, "'" + key + "' must be " + expected);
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

    int positive(const YAML::Node& node, const std::string& key) const {
        const int v = scalar<int>(node, key, "a positive integer");
        if (v <= 0)
            fail(node, "'" + key + "' must be a positive integer, got " + std::to_string(v));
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

}  // namespace marq
