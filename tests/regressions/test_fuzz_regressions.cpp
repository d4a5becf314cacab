// Inputs a fuzz target crashed on (tests/data/fuzz/), read by the parser
// that crashed: each is now a marq::Error with the file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "exhibit_config.h"
#include "marq/app/config.h"
#include "marq/base/error.h"
#include "marq/hal/board.h"
#include "marq/net/state_server.h"
#include "scene/gltf_content.h"

namespace {

const std::filesystem::path kInputs = std::filesystem::path(MARQ_TEST_DATA_DIR) / "fuzz";

template <typename Load>
std::string errorOf(Load load) {
    try {
        load();
    } catch (const marq::Error& e) {
        return e.what();
    }
    return "(accepted)";
}

std::filesystem::path scratch(const std::string& name, const std::string& text) {
    std::filesystem::path file = std::filesystem::path(testing::TempDir()) / name;
    std::ofstream(file) << text;
    return file;
}

// fuzz_state_yaml: "? -" makes a list a mapping key; yaml-cpp's
// BadConversion escaped YamlReader::onlyKeys and ended marq-stated.
TEST(FuzzRegression, StateConfigWithAListAsKey) {
    const auto file = kInputs / "state_yaml-list-as-key.yaml";
    EXPECT_NE(errorOf([&] {
                  marq::net::loadStateServerConfig(file);
              }).find(":6: the keys of the configuration must be names"),
              std::string::npos)
        << errorOf([&] { marq::net::loadStateServerConfig(file); });
}

// The same key in the other readers that iterate mappings.
TEST(FuzzRegression, ListsAsKeysInEveryYamlReader) {
    const auto pipeline = scratch("list_key_pipeline.yaml", "? [a]\n: 1\n");
    EXPECT_NE(errorOf([&] { marq::app::loadPipelineConfig(pipeline); }).find(":1: the keys of"),
              std::string::npos)
        << errorOf([&] { marq::app::loadPipelineConfig(pipeline); });
    const auto lines =
        scratch("list_key_lines.yaml", "board: b\ngpio:\n  lines:\n    ? [a]\n    : 1\n");
    EXPECT_NE(errorOf([&] { marq::hal::loadBoardFile(lines); }).find(":4: the keys of gpio.lines"),
              std::string::npos)
        << errorOf([&] { marq::hal::loadBoardFile(lines); });
    const auto keys =
        scratch("list_key_keys.yaml", "board: b\ninput:\n  keys:\n    ? {a: 1}\n    : select\n");
    EXPECT_NE(errorOf([&] { marq::hal::loadBoardFile(keys); }).find(":4: the keys of input.keys"),
              std::string::npos)
        << errorOf([&] { marq::hal::loadBoardFile(keys); });
}

// fuzz_exhibit_yaml: "board: /" names a directory; the read failed with
// std::ios_base::failure, which escaped loadBoardFile and marq-exhibitd.
TEST(FuzzRegression, ExhibitConfigWhoseBoardIsADirectory) {
    const auto file = kInputs / "exhibit_yaml-board-is-a-directory.yaml";
    const std::string error = errorOf([&] { marq::exhibit::loadExhibitConfig(file); });
    EXPECT_NE(error.find("/: is a directory, not a board file"), std::string::npos) << error;
}

// fuzz_exhibit_yaml: a board path longer than PATH_MAX; is_directory threw
// std::filesystem_error (ENAMETOOLONG), which ended marq-exhibitd.
TEST(FuzzRegression, ExhibitConfigWhoseBoardPathIsTooLong) {
    const auto file = kInputs / "exhibit_yaml-board-name-too-long.yaml";
    const std::string error = errorOf([&] { marq::exhibit::loadExhibitConfig(file); });
    EXPECT_NE(error.find("cannot open board file"), std::string::npos) << error;
}

// The same in the readers built on YamlReader.
TEST(FuzzRegression, ConfigurationThatIsADirectory) {
    const std::filesystem::path directory = testing::TempDir();
    const std::string error = errorOf([&] { marq::app::loadPipelineConfig(directory); });
    EXPECT_NE(error.find("is a directory, not a configuration file"), std::string::npos) << error;
}

// fuzz_gltf_json: an embedded 4 x 4 PNG whose IDAT chunk says 1,677,721,623
// bytes. stb_image, tinygltf's image loader, reallocated its buffer to
// that length before reading (libFuzzer: out-of-memory, malloc(1677721623);
// the file here is that PNG, remade from the find's report). marq's own
// loader (gfx/scene/gltf_images.h) reads through libpng, which allocates
// nothing by chunk length, and says where the PNG ends; the sanitizer
// tree's ASAN_OPTIONS (max_allocation_size_mb=1024) end the test on any
// allocation as large.
TEST(FuzzRegression, GltfPngWhoseIdatClaimsOnePointSixGigabytes) {
    const auto file = kInputs / "gltf_json-png-idat-length-1.6-gb.gltf";
    const std::string error = errorOf([&] { (void)marq::gfx::scene::GltfContent::load(file); });
    if (error.find("no glTF support") != std::string::npos) GTEST_SKIP() << error;
    EXPECT_EQ(error.rfind(file.string() + ": not a readable glTF 2.0 file: image 0 \"quadrants\": "
                                          "cannot decode the PNG: the PNG ends at byte 75, inside "
                                          "a chunk that needs ",
                          0),
              0U)
        << error;
}

}  // namespace
