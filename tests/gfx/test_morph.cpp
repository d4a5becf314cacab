// Vertex animation: glTF morph targets and their weights tracks (linear,
// step, cubic spline) against hand-computed values, the per-node vertex
// buffers, bad morph data, and no allocation per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/gfx/keyframes.h"
#include "marq/gfx/scene_file.h"
#include "marq/gfx/scene_nodes.h"
#include "scene/gltf_content.h"
#include "support/alloc_counter.h"

namespace marq::gfx::scene {
namespace {

const std::filesystem::path kScenes = std::filesystem::path(MARQ_TEST_DATA_DIR) / "scenes";

bool hasGltf() {
    try {
        (void)GltfContent::load(kScenes / "morph.gltf");
        return true;
    } catch (const Error& e) {
        return std::string(e.what()).find("no glTF support") == std::string::npos;
    }
}

// Cubic Hermite basis at s = 1/2: h00 = 1/2, h10 = 1/8, h01 = 1/2, h11 = -1/8;
// at s = 1/4: h00 = 27/32, h10 = 9/64, h01 = 5/32, h11 = -3/64.
TEST(GltfMorph, WeightTracksInterpolateLinearStepAndCubic) {
    WeightsTrack track;
    track.times = {0, 1, 2};
    track.values = {0, 0, 1, 0, 0, 1};
    track.width = 2;
    std::vector<float> w(2);
    const auto at = [&](float t) {
        sampleWeights(track, t, w);
        return w;
    };
    EXPECT_EQ(at(-1), (std::vector<float>{0, 0}));
    EXPECT_EQ(at(1), (std::vector<float>{1, 0}));
    EXPECT_EQ(at(0.25F), (std::vector<float>{0.25F, 0}));
    EXPECT_EQ(at(1.5F), (std::vector<float>{0.5F, 0.5F}));
    EXPECT_EQ(at(9), (std::vector<float>{0, 1}));
    track.interpolation = Interpolation::Step;
    EXPECT_EQ(at(0.99F), (std::vector<float>{0, 0}));
    EXPECT_EQ(at(1.5F), (std::vector<float>{1, 0}));

    // Two keys 2 s apart; per key in-tangents, values, out-tangents.
    track.interpolation = Interpolation::CubicSpline;
    track.times = {0, 2};
    track.values = {0, 0, 0, 0, 2, 0, /**/ 0, 1, 1, 0.5F, 0, 0};
    // t = 1 (s = 1/2): w0 = 2 * 1/8 * 2 + 1/2 * 1 = 1; w1 = 1/2 * 0.5 + 2 * -1/8 * 1 = 0.
    EXPECT_NEAR(at(1)[0], 1.0F, 1e-6F);
    EXPECT_NEAR(at(1)[1], 0.0F, 1e-6F);
    // t = 0.5 (s = 1/4): w0 = 2 * 9/64 * 2 + 5/32 = 0.71875;
    // w1 = 5/32 * 0.5 + 2 * -3/64 * 1 = -0.015625.
    EXPECT_NEAR(at(0.5F)[0], 0.71875F, 1e-6F);
    EXPECT_NEAR(at(0.5F)[1], -0.015625F, 1e-6F);
    // At and past the keys the values themselves, not the tangents.
    EXPECT_EQ(at(0), (std::vector<float>{0, 0}));
    EXPECT_EQ(at(2), (std::vector<float>{1, 0.5F}));
    EXPECT_EQ(at(5), (std::vector<float>{1, 0.5F}));
}

TEST(GltfMorph, TransformTracksFollowTheCubicSplineToo) {
    KeyframeTrack track;
    track.interpolation = Interpolation::CubicSpline;
    track.times = {0, 2};
    track.values = {Vec4f(0, 0, 0, 0), Vec4f(1, 2, 0, 0)};
    track.inTangents = {Vec4f::Zero(), Vec4f(0, 1, 0, 0)};
    track.outTangents = {Vec4f(2, 0, 4, 0), Vec4f::Zero()};
    checkTrack(track, "test");
    // s = 1/2, duration 2: x = 2 * 1/8 * 2 + 1/2 = 1; y = 1/2 * 2 + 2 * -1/8 = 0.75;
    // z = 2 * 1/8 * 4 = 1.
    const Vec3f v = sampleVec3(track, 1);
    EXPECT_NEAR(v.x(), 1.0F, 1e-6F);
    EXPECT_NEAR(v.y(), 0.75F, 1e-6F);
    EXPECT_NEAR(v.z(), 1.0F, 1e-6F);
    track.outTangents.pop_back();
    EXPECT_THROW(checkTrack(track, "test"), Error);

    WeightsTrack weights;
    weights.times = {0, 1};
    weights.width = 2;
    weights.values = {0, 0, 1};
    try {
        checkTrack(weights, "weights");
        FAIL() << "3 numbers for 2 keys of 2 weights were accepted";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "weights: 2 key times of 2 weights need 4 numbers, got 3");
    }
}

TEST(GltfMorph, TargetsAndWeightsAreRead) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto content = GltfContent::load(kScenes / "morph.gltf");
    ASSERT_EQ(content->primitives().size(), 1U);
    const auto& primitives = content->primitives()[0];
    ASSERT_EQ(primitives.size(), 2U);
    ASSERT_EQ(primitives[0].targets.size(), 2U);
    EXPECT_EQ(primitives[0].targets[0].positions.size(), 24U);
    EXPECT_EQ(primitives[0].targets[0].normals.size(), 24U);
    EXPECT_TRUE(primitives[0].targets[1].normals.empty());
    EXPECT_FALSE(primitives[0].computedNormals);
    EXPECT_TRUE(primitives[1].computedNormals);
    // Node 0 has the mesh's weights, node 1 its own; two primitives each.
    EXPECT_EQ(std::vector<float>(content->weights().begin(), content->weights().end()),
              (std::vector<float>{0, 0, 0.25F, 0.75F}));
    EXPECT_EQ(content->morphedMeshes().size(), 4U);
    EXPECT_EQ(content->animations().size(), 4U);
}

/// The morphed cube's vertex `v` for weights w0 (pull) and w1 (squash), as
/// make_morph_gltf.py defines the targets.
Vertex expectedCubeVertex(const Mesh& rest, std::size_t v, float w0, float w1) {
    Vertex out = rest.vertices[v];
    const bool front = out.normal == Vec3f(0, 0, 1);
    const bool top = out.normal == Vec3f(0, 1, 0);
    if (front) {
        out.position.z() += 0.5F * w0;
        out.normal = (out.normal + w0 * Vec3f(0, 0.5F, 0)).normalized();
    }
    if (top) out.position.y() += -0.25F * w1;
    return out;
}

void expectCube(const GltfContent& content, std::size_t morphed, float w0, float w1,
                const std::string& when) {
    const Mesh& rest = content.meshes()[0];
    const Mesh& mesh = content.morphedMeshes()[morphed];
    ASSERT_EQ(mesh.vertices.size(), rest.vertices.size());
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
        const Vertex e = expectedCubeVertex(rest, v, w0, w1);
        EXPECT_LT((mesh.vertices[v].position - e.position).norm(), 1e-6F) << when << " v " << v;
        EXPECT_LT((mesh.vertices[v].normal - e.normal).norm(), 1e-6F) << when << " v " << v;
    }
}

TEST(GltfMorph, AnimationsMoveTheVerticesOfTheirNodeOnly) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    auto content = GltfContent::load(kScenes / "morph.gltf");
    const int linear = content->selectAnimation("linear");
    const int step = content->selectAnimation("step");
    const int cubic = content->selectAnimation("cubic");
    content->animate(-1, 0);
    expectCube(*content, 0, 0, 0, "rest");
    expectCube(*content, 2, 0.25F, 0.75F, "twin at rest");

    content->animate(linear, 0.5F);
    expectCube(*content, 0, 0.5F, 0, "linear 0.5 s");
    content->animate(linear, 1.5F);
    expectCube(*content, 0, 0.5F, 0.5F, "linear 1.5 s");
    content->animate(step, 1.5F);
    expectCube(*content, 0, 1, 0, "step 1.5 s");
    content->animate(cubic, 0.5F);
    expectCube(*content, 0, 0.71875F, -0.015625F, "cubic 0.5 s");
    // The twin is not animated: its own weights stay.
    expectCube(*content, 2, 0.25F, 0.75F, "twin");

    // The tetrahedron's apex (vertex 3) at (0, 0.5, 0) moves up by 0.5 w0
    // and sideways by 0.5 w1; its normals follow the faces.
    content->animate(linear, 1.5F);
    const Mesh& tetra = content->morphedMeshes()[1];
    EXPECT_LT((tetra.vertices[3].position - Vec3f(0.25F, 0.75F, 0)).norm(), 1e-6F);
    const Vec3f& a = tetra.vertices[0].position;
    const Vec3f& b = tetra.vertices[1].position;
    const Vec3f& c = tetra.vertices[3].position;
    const Vec3f faceNormal = (b - a).cross(c - a).normalized();
    // Vertex 0 touches three faces; its normal leans towards this one.
    EXPECT_GT(tetra.vertices[0].normal.dot(faceNormal), 0.5F);
    EXPECT_NEAR(tetra.vertices[0].normal.norm(), 1.0F, 1e-5F);
    EXPECT_NE(tetra.vertices[0].normal, content->meshes()[1].vertices[0].normal);
}

TEST(GltfMorph, RevisionsMoveOnlyWhenTheWeightsChange) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    auto content = GltfContent::load(kScenes / "morph.gltf");
    const int linear = content->selectAnimation("linear");
    content->animate(linear, 0.5F);
    const std::uint64_t animated = content->morphedMeshes()[0].stamp.revision();
    const std::uint64_t twin = content->morphedMeshes()[2].stamp.revision();
    content->animate(linear, 0.5F);
    EXPECT_EQ(content->morphedMeshes()[0].stamp.revision(), animated);
    content->animate(linear, 0.6F);
    EXPECT_GT(content->morphedMeshes()[0].stamp.revision(), animated);
    EXPECT_EQ(content->morphedMeshes()[2].stamp.revision(), twin);
    // The mesh each node draws is its own morphed copy.
    DrawList list;
    RenderState state;
    state.list = &list;
    content->render(state);
    ASSERT_EQ(list.items.size(), 4U);
    EXPECT_EQ(list.items[0].mesh, &content->morphedMeshes()[0]);
    EXPECT_EQ(list.items[3].mesh, &content->morphedMeshes()[3]);
    EXPECT_NE(list.items[0].mesh->stamp.id(), list.items[2].mesh->stamp.id());
}

TEST(GltfMorph, TheWeightsFieldOverridesAndConnects) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    auto scene = loadSceneText(
        "<Scene><Gltf DEF=\"blob\" file=\"morph.gltf\" animation=\"linear\" weights=\"1\"/>"
        "</Scene>",
        kScenes / "inline.xml", {});
    auto& node = static_cast<GltfNode&>(*scene->find("blob"));
    scene->update({{}, 1.5});
    const auto w = node.content()->weights();
    // The first weight of every morphed node replaced, the second kept.
    EXPECT_EQ(std::vector<float>(w.begin(), w.end()), (std::vector<float>{1, 0.5F, 1, 0.75F}));
    expectCube(*node.content(), 0, 1, 0.5F, "override");
    node.weights.set("");
    scene->update({{}, 1.5});
    expectCube(*node.content(), 0, 0.5F, 0.5F, "no override");
}

TEST(GltfMorph, AMorphAnimatorDrivesTheWeightsFromTheSceneFile) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    // Two weights per key, keys at 0, 1 and 3 s; the cubic variant has
    // in-tangents, values and out-tangents per key.
    auto scene = loadSceneText(
        R"(<Scene>
             <MorphAnimator DEF="breathe" times="0 1 3" keyWeights="0 0  1 0.5  0 1"/>
             <MorphAnimator DEF="swell" times="0 2" interpolation="cubic"
                            keyWeights="0 0 0 0 2 0  0 1 1 0.5 0 0"/>
             <Gltf DEF="blob" file="morph.gltf" animation="none"/>
             <Gltf DEF="cubic" file="morph.gltf" animation="none"/>
             <Connect from="breathe.weights" to="blob.weights"/>
             <Connect from="swell.weights" to="cubic.weights"/>
           </Scene>)",
        kScenes / "inline.xml", {});
    const auto& blob = static_cast<const GltfNode&>(*scene->find("blob"));
    const auto& cubic = static_cast<const GltfNode&>(*scene->find("cubic"));
    DrawList list;
    // Connections run after the animations: the morph follows this frame's
    // weights when the scene is drawn.
    const auto frameAt = [&](double timeS) {
        scene->update({{}, timeS});
        scene->render(list);
    };
    frameAt(0.5);
    expectCube(*blob.content(), 0, 0.5F, 0.25F, "linear 0.5 s");
    // The twin's weights are overridden too (both of them).
    expectCube(*blob.content(), 2, 0.5F, 0.25F, "twin, linear 0.5 s");
    expectCube(*cubic.content(), 0, 0.71875F, -0.015625F, "cubic 0.5 s");
    frameAt(2.0);
    expectCube(*blob.content(), 0, 0.5F, 0.75F, "linear 2 s");
    // Looping: 3.5 s is 0.5 s of the next round.
    frameAt(3.5);
    expectCube(*blob.content(), 0, 0.5F, 0.25F, "linear 3.5 s");

    test::startCountingAllocations();
    for (int frame = 0; frame < 60; ++frame) frameAt(frame / 25.0);
    EXPECT_EQ(test::stopCountingAllocations(), 0);

    try {
        (void)loadSceneText(
            "<Scene>\n  <MorphAnimator times=\"0 1\" keyWeights=\"0 1 2\"/>\n</Scene>",
            kScenes / "inline.xml", {});
        FAIL() << "3 weights for 2 keys were accepted";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  (kScenes / "inline.xml").string() +
                      ":2: <MorphAnimator>: field keyWeights has 3 numbers, expected the same "
                      "number of weights for each of the 2 keys");
    }
}

TEST(GltfMorph, NothingIsAllocatedPerFrame) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    for (const char* animation : {"linear", "step", "cubic", "pulse"}) {
        auto scene = loadSceneText(
            "<Scene><Camera projection=\"perspective\"/><Gltf "
            "file=\"morph.gltf\" animation=\"" +
                std::string(animation) + "\"/></Scene>",
            kScenes / "inline.xml", {{}, 160, 120});
        DrawList list;
        scene->update({{}, 0.0});
        scene->render(list);
        test::startCountingAllocations();
        for (int frame = 0; frame < 60; ++frame) {
            scene->update({{}, frame / 25.0});
            scene->render(list);
        }
        EXPECT_EQ(test::stopCountingAllocations(), 0) << animation;
        EXPECT_EQ(list.items.size(), 4U);
    }
}

TEST(GltfMorph, BadMorphDataSaysWhatIsWrong) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    struct Case {
        const char* file;
        const char* reason;
    };
    const Case cases[] = {
        {"bad_morph_target_count.gltf",
         "mesh 0 \"blob\": primitive 1 has 1 morph targets but primitive 0 has 2 (glTF wants "
         "the same number in every primitive)"},
        {"bad_morph_accessor_size.gltf",
         "mesh 0 \"blob\": morph target 1 POSITION: 4 elements, the primitive has 24 vertices"},
        {"bad_morph_accessor_type.gltf",
         "mesh 0 \"blob\": morph target 1 POSITION: expected 3 components per element, the "
         "accessor has 2"},
        {"bad_morph_mesh_weights.gltf", "mesh 0 \"blob\": 3 weights for 2 morph targets"},
        {"bad_morph_node_weights.gltf",
         "node \"twin\": 1 weights for the 2 morph targets of its mesh 0 \"blob\""},
        {"bad_morph_animation_output.gltf",
         "animation \"linear\": weights of node 0: 3 key times of 2 morph targets need 6 "
         "numbers, the output has 12"},
        {"bad_morph_channel_node.gltf",
         "animation \"linear\": a weights channel targets node 2, which has no mesh with morph "
         "targets"},
        {"bad_morph_buffer_view.gltf",
         "mesh 0 \"blob\": morph target 1 POSITION: accessor reads past its buffer"},
    };
    for (const Case& c : cases) {
        const std::filesystem::path file = kScenes / c.file;
        try {
            (void)GltfContent::load(file);
            ADD_FAILURE() << c.file << " was accepted";
        } catch (const Error& e) {
            const std::string message = e.what();
            EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0U) << message;
            EXPECT_NE(message.find(c.reason), std::string::npos)
                << c.file << ": got \"" << message << "\"";
        }
    }
}

}  // namespace
}  // namespace marq::gfx::scene
