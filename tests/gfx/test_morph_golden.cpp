// Golden images for vertex animation: the morph-animated glTF drawn by the
// software backend and by GLES2 at several times must match (the CPU
// evaluates the morph once; GL re-uploads the vertices when their revision
// moves), and a scene loaded after another one was destroyed is drawn right.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "golden_support.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/scene_file.h"

namespace marq::gfx::scene {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
const std::filesystem::path kScenes = std::filesystem::path(MARQ_TEST_DATA_DIR) / "scenes";

CameraModel camera() {
    CameraModel c;
    c.width = kWidth;
    c.height = kHeight;
    c.fx = c.fy = 140;
    c.cx = 78.5;
    c.cy = 60.5;
    return c;
}

std::unique_ptr<Compositor> make(const std::string& backend) {
    CompositorConfig config;
    config.backend = backend;
    config.width = kWidth;
    config.height = kHeight;
    config.camera = camera();
    return createCompositor(config);
}

constexpr const char* kMorphScene = R"(<Scene>
  <Camera projection="calibration" near="0.1" far="20"/>
  <DirectionalLight direction="0.3 0.5 0.8"/>
  <Transform translation="-0.8 0.1 4" rotation="1 0.4 0 3.6" scale="0.9 0.9 0.9"/>
  <Gltf file="morph.gltf" animation="pulse"/>
</Scene>)";

constexpr const char* kBoxScene = R"(<Scene>
  <Camera projection="calibration" near="0.1" far="20"/>
  <Transform translation="0.2 0 3" rotation="0 1 1 0.5"/>
  <Gltf file="box.gltf" animation="spin"/>
</Scene>)";

struct Comparison {
    long drawn = 0;   ///< pixels that are not the video
    long exact = 0;   ///< identical in both pictures
    long beyond = 0;  ///< differing by more than 3 in a channel
    int worst = 0;
    std::vector<Xrgb> gl;
};

class GltfMorphGolden : public ::testing::Test {
protected:
    void SetUp() override {
        std::string reason;
        gl_ = gfx::test::makeEglOrSayWhy(make, reason);
        if (!gl_) GTEST_SKIP() << reason;
        try {
            (void)loadSceneText(kMorphScene, kScenes / "inline.xml", {camera(), kWidth, kHeight});
        } catch (const Error& e) {
            if (std::string(e.what()).find("no glTF support") != std::string::npos) {
                GTEST_SKIP() << "built without MARQ_WITH_GLTF";
            }
            throw;
        }
        software_ = make("software");
        luma_.resize(static_cast<std::size_t>(kWidth) * kHeight);
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                luma_[static_cast<std::size_t>(y) * kWidth + x] =
                    static_cast<std::uint8_t>(30 + (x * 3 + y * 2) % 140);
            }
        }
        frame_.width = kWidth;
        frame_.height = kHeight;
        frame_.planes[0] = {luma_.data(), kWidth};
        frame_.planeCount = 1;
    }

    static std::vector<Xrgb> pixels(Compositor& compositor, const capture::Frame& frame,
                                    const DrawList& list) {
        compositor.drawVideo(frame);
        compositor.drawMeshes(list);
        const FramebufferView view = compositor.finish();
        std::vector<Xrgb> out;
        for (int y = 0; y < view.height; ++y) {
            for (int x = 0; x < view.width; ++x) out.push_back(view.at(x, y));
        }
        return out;
    }

    Comparison compare(const Scene& scene, double timeS, const std::string& what) {
        scene.render(list_);
        const std::vector<Xrgb> a = pixels(*software_, frame_, list_);
        Comparison c;
        c.gl = pixels(*gl_, frame_, list_);
        for (std::size_t i = 0; i < a.size(); ++i) {
            const int d = gfx::test::channelDiff(a[i], c.gl[i]);
            c.worst = std::max(c.worst, d);
            c.beyond += d > 3;
            c.exact += d == 0;
            c.drawn += a[i] != Xrgb{luma_[i]} * 0x010101U;
        }
        EXPECT_GT(c.drawn, 800) << what << " t " << timeS << ": the scene must be on screen";
        EXPECT_LE(c.beyond, static_cast<long>(a.size()) / 200)
            << what << " t " << timeS << ": " << c.beyond << " pixels differ by more than 3, worst "
            << c.worst;
        EXPECT_GE(c.exact, static_cast<long>(a.size()) * 9 / 10) << what << " t " << timeS;
        std::cout << "morph golden: " << what << " t " << timeS << " s: " << c.drawn
                  << " scene pixels, " << c.exact << " of " << a.size() << " identical, "
                  << c.beyond << " beyond 3, worst " << c.worst << "\n";
        return c;
    }

    std::unique_ptr<Compositor> gl_, software_;
    std::vector<std::uint8_t> luma_;
    capture::Frame frame_;
    DrawList list_;
};

long differing(const std::vector<Xrgb>& a, const std::vector<Xrgb>& b) {
    long n = 0;
    for (std::size_t i = 0; i < a.size(); ++i) n += gfx::test::channelDiff(a[i], b[i]) > 3;
    return n;
}

TEST_F(GltfMorphGolden, SoftwareAndGlesDrawTheSameMorphAtSeveralTimes) {
    auto scene = loadSceneText(kMorphScene, kScenes / "inline.xml", {camera(), kWidth, kHeight});
    std::vector<std::vector<Xrgb>> pictures;
    // "pulse": weights 0 -> 1 -> 0 over 1 s; back at the rest shape at 1 s.
    for (const double timeS : {0.0, 0.25, 0.5, 0.8, 1.0}) {
        scene->update({{}, timeS});
        pictures.push_back(compare(*scene, timeS, "morph.gltf").gl);
    }
    // The GL picture follows the morph (a stale vertex buffer would not).
    EXPECT_GT(differing(pictures[0], pictures[2]), 300);
    EXPECT_GT(differing(pictures[1], pictures[2]), 100);
    EXPECT_EQ(differing(pictures[0], pictures[4]), 0);
}

TEST_F(GltfMorphGolden, ASceneLoadedAfterAnotherWasDestroyedIsDrawnRight) {
    for (int round = 0; round < 3; ++round) {
        auto morph =
            loadSceneText(kMorphScene, kScenes / "inline.xml", {camera(), kWidth, kHeight});
        morph->update({{}, 0.3 + 0.2 * round});
        (void)compare(*morph, 0.3 + 0.2 * round, "morph.gltf, round " + std::to_string(round));
        morph.reset();
        // Freed memory is reused: box.gltf's meshes may land where morph.gltf's were.
        auto box = loadSceneText(kBoxScene, kScenes / "inline.xml", {camera(), kWidth, kHeight});
        box->update({{}, 0.5});
        (void)compare(*box, 0.5, "box.gltf, round " + std::to_string(round));
    }
}

}  // namespace
}  // namespace marq::gfx::scene
