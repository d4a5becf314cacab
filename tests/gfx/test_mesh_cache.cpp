// The EGL backend's GL copies of meshes and textures follow the content's
// identity and revision (ContentStamp), not its address: a new mesh or
// texture built where a destroyed one was, and vertices edited in place, are
// drawn as the software backend draws them.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "golden_support.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/primitives.h"

namespace marq::gfx {
namespace {

constexpr int kWidth = 96;
constexpr int kHeight = 72;

CameraModel camera() {
    CameraModel c;
    c.width = kWidth;
    c.height = kHeight;
    c.fx = c.fy = 90;
    c.cx = 47.5;
    c.cy = 35.5;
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

class GfxMeshCache : public ::testing::Test {
protected:
    void SetUp() override {
        std::string reason;
        gl_ = test::makeEglOrSayWhy(make, reason);
        if (!gl_) GTEST_SKIP() << reason;
        software_ = make("software");
        luma_.assign(static_cast<std::size_t>(kWidth) * kHeight, 40);
        frame_.width = kWidth;
        frame_.height = kHeight;
        frame_.planes[0] = {luma_.data(), kWidth};
        frame_.planeCount = 1;
        list_.light.towardsLight = Vec3f(0.3F, -0.5F, -0.8F).normalized();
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

    /// Draws the list with both backends; expects them to agree and returns
    /// the GL picture.
    std::vector<Xrgb> drawBoth(const std::string& what) {
        const std::vector<Xrgb> a = pixels(*software_, frame_, list_);
        const std::vector<Xrgb> b = pixels(*gl_, frame_, list_);
        long beyond = 0;
        long drawn = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            beyond += test::channelDiff(a[i], b[i]) > 3;
            drawn += a[i] != 0x282828U;
        }
        EXPECT_GT(drawn, 300) << what << ": the mesh must be on screen";
        EXPECT_LE(beyond, static_cast<long>(a.size()) / 200) << what;
        std::cout << "mesh cache: " << what << ": " << drawn << " mesh pixels, " << beyond
                  << " differ by more than 3\n";
        return b;
    }

    static long differing(const std::vector<Xrgb>& a, const std::vector<Xrgb>& b) {
        long n = 0;
        for (std::size_t i = 0; i < a.size(); ++i) n += test::channelDiff(a[i], b[i]) > 3;
        return n;
    }

    DrawItem itemAt(const Mesh* mesh, const Vec3f& position) const {
        DrawItem item;
        item.mesh = mesh;
        item.modelView =
            (Eigen::Translation3f(position) * Eigen::AngleAxisf(0.6F, Vec3f(1, 1, 0).normalized()) *
             Eigen::Scaling(0.1F))
                .matrix();
        item.material.diffuse = Vec4f(1, 0.6F, 0.2F, 1);
        return item;
    }

    std::unique_ptr<Compositor> gl_, software_;
    std::vector<std::uint8_t> luma_;
    capture::Frame frame_;
    DrawList list_;
};

TEST_F(GfxMeshCache, ANewMeshWhereAnOldOneWasIsDrawnAnew) {
    // std::optional keeps its value in place: the second mesh has the first
    // one's address (and its vertex and index counts), which a cache keyed on
    // the address would take for the old mesh.
    std::optional<Mesh> slot(unitCube());
    const Mesh* address = &*slot;
    list_.items = {itemAt(address, Vec3f(0, 0, 0.5F))};
    const std::vector<Xrgb> first = drawBoth("cube");
    slot.reset();
    slot.emplace(unitCube());
    ASSERT_EQ(&*slot, address);
    for (Vertex& v : slot->vertices) v.position = v.position.cwiseProduct(Vec3f(2.2F, 0.6F, 1));
    const std::vector<Xrgb> second = drawBoth("a flat box at the same address");
    EXPECT_GT(differing(first, second), 200) << "the GL picture still shows the old mesh";
}

TEST_F(GfxMeshCache, ANewTextureWhereAnOldOneWasIsUploadedAnew) {
    std::optional<Texture> slot(checkerTexture(16));
    const Texture* address = &*slot;
    const Mesh cube = unitCube();
    list_.items = {itemAt(&cube, Vec3f(0, 0, 0.4F))};
    list_.items[0].material.diffuse = Vec4f(1, 1, 1, 1);
    list_.items[0].material.texture = address;
    const std::vector<Xrgb> first = drawBoth("checker");
    slot.reset();
    slot.emplace(checkerTexture(16));
    ASSERT_EQ(&*slot, address);
    std::fill(slot->texels.begin(), slot->texels.end(), 0xFF2060E0U);
    const std::vector<Xrgb> second = drawBoth("a blue texture at the same address");
    EXPECT_GT(differing(first, second), 200) << "the GL picture still shows the old texture";
}

TEST_F(GfxMeshCache, EditsInPlaceAreUploadedWhenTheRevisionMoves) {
    Mesh mesh = unitCube();
    list_.items = {itemAt(&mesh, Vec3f(0, 0, 0.5F))};
    const std::vector<Xrgb> first = drawBoth("cube");
    const std::uint64_t id = mesh.stamp.id();
    for (Vertex& v : mesh.vertices) v.position.x() *= 2.5F;
    mesh.stamp.bump();
    EXPECT_EQ(mesh.stamp.id(), id);
    const std::vector<Xrgb> stretched = drawBoth("stretched in place");
    EXPECT_GT(differing(first, stretched), 200);
    // A copy is another object: its own id.
    const Mesh copy = mesh;
    EXPECT_NE(copy.stamp.id(), mesh.stamp.id());
    list_.items[0].mesh = &copy;
    (void)drawBoth("a copy");
}

TEST_F(GfxMeshCache, UnusedCopiesAreDeletedAndRemadeWhenDrawnAgain) {
    // 200 frames of other content let the first mesh's GL copy go (after 120
    // frames unused); drawing it again must upload it again, correctly.
    const Mesh a = unitCube();
    const Mesh b = uvSphere(12, 6);
    list_.items = {itemAt(&a, Vec3f(0, 0, 0.5F))};
    const std::vector<Xrgb> first = drawBoth("cube");
    list_.items = {itemAt(&b, Vec3f(0, 0, 0.5F))};
    for (int frame = 0; frame < 200; ++frame) {
        gl_->drawVideo(frame_);
        gl_->drawMeshes(list_);
        (void)gl_->finish();
    }
    list_.items = {itemAt(&a, Vec3f(0, 0, 0.5F))};
    const std::vector<Xrgb> again = drawBoth("the cube after 200 frames away");
    EXPECT_EQ(differing(first, again), 0);
}

}  // namespace
}  // namespace marq::gfx
