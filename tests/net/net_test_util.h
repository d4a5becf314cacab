#pragma once
/// \file
/// Shared fixtures for the net tests: the thesis' dungeon game as a state,
/// and a scratch directory removed after each test.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace marq::net::test {

/// The game state of thesis figure 5.4, with players and a lockable key.
inline constexpr const char* kDungeonXml =
    "<Game name=\"Dungeon\">"
    "<Level id=\"2\"/>"
    "<Enemy name=\"Dragon\" state=\"alive\" hp=\"120\"/>"
    "<Enemy name=\"Goblin\" state=\"alive\" hp=\"15\"/>"
    "<Player name=\"ann\" x=\"1.5\" y=\"0\"><Inventory/></Player>"
    "<Player name=\"bob\" x=\"-3\" y=\"2\"><Inventory><Item kind=\"torch\"/></Inventory></Player>"
    "<Key id=\"gate\" holder=\"none\"/>"
    "</Game>";

class ScratchDir {
public:
    explicit ScratchDir(
        const std::filesystem::path& base = std::filesystem::temp_directory_path()) {
        std::string pattern = (base / "marq-net-test-XXXXXX").string();
        if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
        path_ = pattern;
    }
    ~ScratchDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path_, ignored);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

}  // namespace marq::net::test
