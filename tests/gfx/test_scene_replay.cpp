// The `scene:` configuration key: marq replay and marqd draw the scene file
// instead of the marker cubes (through app::buildPipeline and FrameLoop, as
// both programs do).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "marq/app/config.h"
#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/base/error.h"

namespace marq::app {
namespace {

const std::filesystem::path kGenerated = MARQ_GENERATED_DIR;

std::filesystem::path writeConfig(const std::string& name, const std::string& sceneXml) {
    const auto dir = kGenerated / "scene_replay";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / (name + ".xml")) << sceneXml;
    const auto config = dir / (name + ".yaml");
    std::ofstream(config) << "source:\n  path: " << (kGenerated / "small.y4m").string()
                          << "\ncamera:\n  calibration: "
                          << (kGenerated / "small.calib.yaml").string()
                          << "\ntracker:\n  marker_size: 0.08\nscene: " << name << ".xml\n";
    return config;
}

TEST(SceneConfig, ReplayDrawsTheConfiguredSceneInsteadOfTheCubes) {
    // A red cube 10 cm wide, 50 cm straight ahead: unlit (ambient 1), so
    // the picture's centre is exactly red.
    const auto file = writeConfig("ahead",
                                  "<Scene>\n  <Transform translation=\"0 0 0.5\"/>\n"
                                  "  <Material diffuse=\"1 0 0\" ambient=\"1\"/>\n"
                                  "  <Cube size=\"0.1\"/>\n</Scene>\n");
    const PipelineConfig config = loadPipelineConfig(file);
    ASSERT_TRUE(config.scene.has_value());
    EXPECT_EQ(*config.scene, file.parent_path() / "ahead.xml");
    Pipeline pipeline = buildPipeline(config);
    ASSERT_NE(pipeline.scene, nullptr);
    ASSERT_NE(pipeline.compositor, nullptr);

    RunStats stats(8);
    FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(), nullptr, stats);
    loop.setScene(pipeline.scene.get());
    loop.setMarkerCubes(pipeline.markerCubes.get());
    ASSERT_TRUE(loop.runFrame());
    // "software" hands out the same picture until the next frame.
    const gfx::FramebufferView withScene = pipeline.compositor->finish();
    // Above the centre: inside the cube (about 32 px each way at this
    // distance) but clear of the marker overlay, whose outline of marker 7
    // runs through the centre column below y = 117 in this video.
    const int cx = withScene.width / 2;
    const int cy = withScene.height / 2 - 12;
    EXPECT_EQ(withScene.at(cx, cy), gfx::rgb(255, 0, 0));

    loop.setScene(nullptr);
    ASSERT_TRUE(loop.runFrame());
    const gfx::FramebufferView withCubes = pipeline.compositor->finish();
    EXPECT_NE(withCubes.at(cx, cy), gfx::rgb(255, 0, 0));
}

TEST(SceneConfig, ABadSceneFileStopsThePipelineNamingItsLine) {
    const auto file = writeConfig("broken", "<Scene>\n  <Cube sise=\"1\"/>\n</Scene>\n");
    try {
        (void)buildPipeline(loadPipelineConfig(file));
        FAIL() << "built a pipeline with a broken scene";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).rfind((file.parent_path() / "broken.xml").string() +
                                                  ":2: <Cube> has no field \"sise\"",
                                              0),
                  0U)
            << e.what();
    }
}

}  // namespace
}  // namespace marq::app
