// The scene graph: fields and reflection, connections, the nodes' effect on
// the draw list, keyframes, the XML loader and its errors, glTF content.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/scene_file.h"
#include "marq/gfx/scene_nodes.h"
#include "scene/gltf_content.h"
#include "support/alloc_counter.h"

namespace marq::gfx::scene {
namespace {

const std::filesystem::path kScenes = std::filesystem::path(MARQ_TEST_DATA_DIR) / "scenes";

CameraModel camera160() {
    CameraModel c;
    c.width = 160;
    c.height = 120;
    c.fx = c.fy = 140;
    c.cx = 79.5;
    c.cy = 59.5;
    return c;
}

SceneContext context160() { return {camera160(), 160, 120}; }

Vec3f translationOf(const Mat4f& m) { return m.col(3).head<3>(); }
Eigen::Matrix3f linearOf(const Mat4f& m) { return m.block(0, 0, 3, 3); }

Detection detection(int id, const Vec3& t) {
    Detection d;
    d.id = id;
    d.hasPose = true;
    // Facing the camera: marker z towards the viewer.
    d.markerToCamera.R = Vec3(1, -1, -1).asDiagonal();
    d.markerToCamera.t = t;
    return d;
}

Mat4f poseMatrix(const Detection& d) {
    Mat4f m = Mat4f::Identity();
    m.block(0, 0, 3, 3) = d.markerToCamera.R.cast<float>();
    m.block(0, 3, 3, 1) = d.markerToCamera.t.cast<float>();
    return m;
}

bool hasGltf() {
    try {
        (void)GltfContent::load(kScenes / "box.gltf");
        return true;
    } catch (const Error& e) {
        return std::string(e.what()).find("no glTF support") == std::string::npos;
    }
}

// ---- fields and reflection ----------------------------------------------

TEST(SceneFields, ParseEveryTypeAndPrintItBack) {
    Transform t;
    t.translation.set("1, 2  -3.5");
    EXPECT_EQ(t.translation.get(), Vec3f(1, 2, -3.5F));
    EXPECT_EQ(t.translation.text(), "1 2 -3.5");
    t.rotation.set("0 0 2 1.5707963");  // the axis is normalized
    const Vec3f x = t.rotation.get() * Vec3f::UnitX();
    EXPECT_NEAR(x.y(), 1.0F, 1e-6F);
    EXPECT_NEAR(x.x(), 0.0F, 1e-6F);

    MaterialNode m;
    m.diffuse.set("0.5 0.25 1");
    EXPECT_EQ(m.diffuse.get(), Vec4f(0.5F, 0.25F, 1, 1));  // alpha defaults to opaque
    m.texture.set("checker");
    EXPECT_EQ(m.texture.get(), 1);

    MatrixTransform mt;
    mt.matrix.set("1 0 0 4  0 1 0 5  0 0 1 6  0 0 0 1");
    EXPECT_EQ(translationOf(mt.matrix.get()), Vec3f(4, 5, 6));

    Switch s;
    s.whichChild.set("-2");
    EXPECT_EQ(s.whichChild.get(), Switch::kAll);
    MarkerNode marker;
    marker.visible.set("true");
    EXPECT_TRUE(marker.visible.get());
}

TEST(SceneFields, BadTextIsRejectedWithWhatWasExpectedAndChangesNothing) {
    Transform t;
    t.translation.set("1 2 3");
    const auto version = t.translation.version();
    try {
        t.translation.set("1 2");
        FAIL() << "accepted two numbers";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "expected 3 numbers (x y z), got \"1 2\"");
    }
    EXPECT_THROW(t.translation.set("1 2 x"), Error);
    EXPECT_THROW(t.translation.set("1 2 nan"), Error);
    EXPECT_EQ(t.translation.get(), Vec3f(1, 2, 3));
    EXPECT_EQ(t.translation.version(), version);

    MaterialNode m;
    EXPECT_THROW(m.diffuse.set("1 0 2"), Error);  // outside [0,1]
    EXPECT_THROW(m.texture.set("wood"), Error);
    Switch s;
    EXPECT_THROW(s.whichChild.set("1.5"), Error);
    EXPECT_THROW(s.whichChild.set(""), Error);
    EXPECT_THROW(t.rotation.set("0 0 0 1"), Error);  // no axis
}

TEST(SceneReflection, NodesListTheirFieldsAndAreMadeByName) {
    const std::unique_ptr<Node> node = createNode("Transform");
    ASSERT_NE(node, nullptr);
    EXPECT_EQ(node->typeName(), "Transform");
    std::vector<std::string> names;
    for (const Field* f : node->fields()) names.push_back(f->name());
    EXPECT_EQ(names, (std::vector<std::string>{"translation", "rotation", "scale"}));
    ASSERT_NE(node->field("scale"), nullptr);
    EXPECT_EQ(node->field("scale")->type(), FieldType::Vec3);
    node->field("scale")->set("2 2 2");
    EXPECT_EQ(static_cast<Transform&>(*node).scale.get(), Vec3f(2, 2, 2));
    EXPECT_EQ(node->field("size"), nullptr);
    EXPECT_EQ(createNode("Cuboid"), nullptr);

    for (const char* type : {"Group", "Separator", "Switch", "Transform", "MatrixTransform",
                             "Material", "DirectionalLight", "Camera", "Cube", "Sphere",
                             "Billboard", "Text", "Marker", "PoseAnimator", "Gltf"}) {
        const auto made = createNode(type);
        ASSERT_NE(made, nullptr) << type;
        EXPECT_EQ(made->typeName(), type);
    }
}

struct Probe : Node {
    std::string_view typeName() const override { return "Probe"; }
    IntField hits{*this, "hits", 0};
};

TEST(SceneReflection, ApplicationsRegisterTheirOwnNodes) {
    registerNodeType("Probe", [] { return std::make_unique<Probe>(); });
    const auto names = nodeTypeNames();
    EXPECT_NE(std::find(names.begin(), names.end(), "Probe"), names.end());
    const auto scene =
        loadSceneText("<Scene><Probe DEF=\"p\" hits=\"7\"/></Scene>", "probe.xml", context160());
    const auto* probe = dynamic_cast<Probe*>(scene->find("p"));
    ASSERT_NE(probe, nullptr);
    EXPECT_EQ(probe->hits.get(), 7);
}

// ---- traversal ----------------------------------------------------------

TEST(SceneRender, SeparatorRestoresTransformAndMaterial) {
    Scene scene(context160());
    auto& sep = scene.make<Separator>();
    auto& move = scene.make<Transform>();
    move.translation.setValue(Vec3f(1, 0, 0));
    auto& red = scene.make<MaterialNode>();
    red.diffuse.setValue(Vec4f(1, 0, 0, 1));
    auto& inside = scene.make<CubeNode>();
    auto& outside = scene.make<CubeNode>();
    outside.size.setValue(2.0F);
    scene.root().addChild(sep);
    sep.addChild(move);
    sep.addChild(red);
    sep.addChild(inside);
    scene.root().addChild(outside);
    scene.prepare({});
    DrawList list;
    scene.render(list);
    ASSERT_EQ(list.items.size(), 2U);
    EXPECT_EQ(translationOf(list.items[0].modelView), Vec3f(1, 0, 0));
    EXPECT_EQ(list.items[0].material.diffuse, Vec4f(1, 0, 0, 1));
    EXPECT_EQ(list.items[1].modelView, (Mat4f(Vec4f(2, 2, 2, 1).asDiagonal())));
    EXPECT_EQ(list.items[1].material.diffuse, Material{}.diffuse);  // the traversal's default
    EXPECT_FALSE(list.projection.has_value());  // no Camera node: the backend's own
}

TEST(SceneRender, SwitchChoosesOneChildNoneOrAll) {
    Scene scene(context160());
    auto& sw = scene.make<Switch>();
    auto& small = scene.make<CubeNode>();
    auto& big = scene.make<CubeNode>();
    big.size.setValue(3.0F);
    scene.root().addChild(sw);
    sw.addChild(small);
    sw.addChild(big);
    scene.prepare({});
    DrawList list;
    const auto sizes = [&] {
        scene.render(list);
        std::vector<float> s;
        for (const DrawItem& item : list.items) s.push_back(item.modelView(0, 0));
        return s;
    };
    EXPECT_EQ(sizes(), std::vector<float>{1.0F});
    sw.whichChild.setValue(1);
    EXPECT_EQ(sizes(), std::vector<float>{3.0F});
    sw.whichChild.setValue(Switch::kNone);
    EXPECT_TRUE(sizes().empty());
    sw.whichChild.setValue(7);
    EXPECT_TRUE(sizes().empty());
    sw.whichChild.setValue(Switch::kAll);
    EXPECT_EQ(sizes(), (std::vector<float>{1.0F, 3.0F}));
}

TEST(SceneRender, TransformIsTranslationRotationScaleAndFollowsChanges) {
    Transform t;
    t.translation.set("1 2 3");
    t.rotation.set("0 0 1 1.5707963");
    t.scale.set("2 2 2");
    const Vec4f p = t.matrix() * Vec4f(1, 0, 0, 1);  // scaled to 2, turned onto y, moved
    EXPECT_NEAR(p.x(), 1.0F, 1e-5F);
    EXPECT_NEAR(p.y(), 4.0F, 1e-5F);
    EXPECT_NEAR(p.z(), 3.0F, 1e-5F);
    t.scale.set("1 1 1");
    EXPECT_NEAR((t.matrix() * Vec4f(1, 0, 0, 1)).y(), 3.0F, 1e-5F);
}

TEST(SceneRender, BillboardFacesTheCameraKeepingPositionAndScale) {
    Scene scene(context160());
    auto& turn = scene.make<Transform>();
    turn.rotation.set("1 1 0 0.7");
    turn.translation.set("0.1 0 0.5");
    turn.scale.set("0.5 0.5 0.5");
    auto& board = scene.make<Billboard>();
    auto& cube = scene.make<CubeNode>();
    scene.root().addChild(turn);
    scene.root().addChild(board);
    board.addChild(cube);
    scene.prepare({});
    DrawList list;
    scene.render(list);
    ASSERT_EQ(list.items.size(), 1U);
    const Mat4f& mv = list.items[0].modelView;
    // y up on the picture is -y in the eye frame; z towards the viewer is -z.
    EXPECT_TRUE(
        linearOf(mv).isApprox(Vec3f(0.5F, -0.5F, -0.5F).asDiagonal().toDenseMatrix(), 1e-5F));
    EXPECT_TRUE(translationOf(mv).isApprox(Vec3f(0.1F, 0, 0.5F)));
}

TEST(SceneRender, LightDirectionIsTakenIntoTheEyeFrame) {
    Scene scene(context160());
    auto& turn = scene.make<Transform>();
    turn.rotation.set("0 1 0 1.5707963");  // z turns onto x
    auto& light = scene.make<DirectionalLightNode>();
    light.direction.set("0 0 1");
    light.intensity.set("0.5");
    scene.root().addChild(turn);
    scene.root().addChild(light);
    scene.prepare({});
    DrawList list;
    scene.render(list);
    EXPECT_TRUE(list.light.towardsLight.isApprox(Vec3f(-1, 0, 0), 1e-5F));
    EXPECT_FLOAT_EQ(list.light.intensity, 0.5F);
}

TEST(SceneRender, CameraNodeGivesTheDrawListItsProjection) {
    Scene scene(context160());
    auto& cam = scene.make<CameraNode>();
    cam.nearM.set("0.05");
    cam.farM.set("5");
    scene.root().addChild(cam);
    scene.prepare({{}, &scene.context()});
    DrawList list;
    scene.render(list);
    ASSERT_TRUE(list.projection.has_value());
    EXPECT_TRUE(list.projection->isApprox(projectionFor(camera160(), 160, 120, {0.05F, 5.0F})));

    cam.projectionType.set("perspective");
    cam.fovY.set("1.0");
    scene.render(list);
    const float f = 1.0F / std::tan(0.5F);
    EXPECT_NEAR((*list.projection)(1, 1), f, 1e-5F);
    EXPECT_NEAR((*list.projection)(0, 0), f * 120.0F / 160.0F, 1e-5F);
    EXPECT_NEAR((*list.projection)(0, 2), 0.0F, 1e-6F);  // symmetric

    Scene uncalibrated(SceneContext{std::nullopt, 160, 120});
    uncalibrated.root().addChild(uncalibrated.make<CameraNode>());
    EXPECT_THROW(uncalibrated.prepare({{}, &uncalibrated.context()}), NodeError);
}

TEST(SceneRender, TextReportsWhereItsAnchorLandsOnThePicture) {
    Scene scene(context160());
    auto& place = scene.make<Transform>();
    place.translation.set("0.02 -0.01 0.4");
    auto& text = scene.make<TextNode>();
    text.string.set("hello");
    text.color.set("1 0 0");
    scene.root().addChild(place);
    scene.root().addChild(text);
    scene.prepare({});
    DrawList list;
    std::vector<SceneText> texts;
    scene.render(list, &texts);
    ASSERT_EQ(texts.size(), 1U);
    EXPECT_EQ(texts[0].text, "hello");
    EXPECT_EQ(texts[0].color, 0xFFFF0000U);
    const Vec2 expected = *camera160().project(Vec3(0.02, -0.01, 0.4));
    EXPECT_NEAR(texts[0].pixel.x(), expected.x(), 1e-3);
    EXPECT_NEAR(texts[0].pixel.y(), expected.y(), 1e-3);
    EXPECT_FLOAT_EQ(texts[0].depthM, 0.4F);
}

// ---- connections --------------------------------------------------------

TEST(SceneConnections, MarkerPoseStreamsIntoATransformAndVisibilityIntoASwitch) {
    Scene scene(context160());
    auto& marker = scene.make<MarkerNode>();
    marker.id.setValue(4);
    auto& sw = scene.make<Switch>();
    auto& sep = scene.make<Separator>();
    auto& onMarker = scene.make<MatrixTransform>();
    auto& cube = scene.make<CubeNode>();
    scene.root().addChild(marker);
    scene.root().addChild(sw);
    sw.addChild(sep);
    sep.addChild(onMarker);
    sep.addChild(cube);
    scene.connect(marker.pose, onMarker.matrix);
    scene.connect(marker.visible, sw.whichChild);
    scene.prepare({});

    DrawList list;
    scene.update({});
    scene.render(list);
    EXPECT_TRUE(list.items.empty()) << "marker 4 not seen yet";

    const std::vector<Detection> seen{detection(7, Vec3(0, 0, 1)),
                                      detection(4, Vec3(0.1, 0.02, 0.5))};
    scene.update({seen, 0.0});
    scene.render(list);
    ASSERT_EQ(list.items.size(), 1U);
    EXPECT_TRUE(list.items[0].modelView.isApprox(poseMatrix(seen[1])));

    scene.update({std::span(seen).first(1), 0.04});
    scene.render(list);
    EXPECT_TRUE(list.items.empty()) << "marker 4 lost";
    EXPECT_TRUE(onMarker.matrix.get().isApprox(poseMatrix(seen[1]))) << "the last pose is kept";
}

TEST(SceneConnections, IncompatibleFieldsCannotBeConnected) {
    Scene scene;
    auto& marker = scene.make<MarkerNode>();
    auto& t = scene.make<Transform>();
    auto& m = scene.make<MaterialNode>();
    EXPECT_THROW(scene.connect(marker.pose, t.translation), Error);
    EXPECT_THROW(scene.connect(t.scale, t.scale), Error);
    EXPECT_THROW(scene.connect(m.texture, m.texture), Error);
    EXPECT_NO_THROW(scene.connect(t.scale, t.translation));
    EXPECT_EQ(scene.connectionCount(), 1U);
}

TEST(SceneConnections, ChainsSettleInOneFrameAndOnlyChangesAreCopied) {
    Scene scene;
    auto& a = scene.make<Transform>();
    auto& b = scene.make<Transform>();
    auto& c = scene.make<Transform>();
    a.translation.set("1 2 3");
    scene.connect(a.translation, b.translation);
    scene.connect(b.translation, c.translation);
    scene.prepare({});
    scene.update({});
    EXPECT_EQ(c.translation.get(), Vec3f(1, 2, 3));
    const auto version = c.translation.version();
    scene.update({});
    EXPECT_EQ(c.translation.version(), version) << "unchanged source, nothing copied";
    a.translation.set("4 5 6");
    scene.update({});
    EXPECT_EQ(c.translation.get(), Vec3f(4, 5, 6));
}

// ---- keyframes ----------------------------------------------------------

TEST(SceneKeyframes, PoseAnimatorInterpolatesLinearlySlerpsAndSteps) {
    Scene scene;
    auto& anim = scene.make<PoseAnimator>();
    anim.times.set("0 1 3");
    anim.translations.set("0 0 0  2 0 0  2 4 0");
    anim.rotations.set("0 0 1 0  0 0 1 1.5707963  0 0 1 3.1415927");
    auto& t = scene.make<Transform>();
    scene.connect(anim.translation, t.translation);
    scene.connect(anim.rotation, t.rotation);
    scene.prepare({});

    scene.update({{}, 0.25});
    EXPECT_TRUE(t.translation.get().isApprox(Vec3f(0.5F, 0, 0)));
    EXPECT_NEAR(Eigen::AngleAxisf(t.rotation.get()).angle(), std::numbers::pi_v<float> / 8, 1e-5F);
    scene.update({{}, 2.0});
    EXPECT_TRUE(t.translation.get().isApprox(Vec3f(2, 2, 0)));
    EXPECT_NEAR(Eigen::AngleAxisf(t.rotation.get()).angle(), 3 * std::numbers::pi_v<float> / 4,
                1e-5F);
    scene.update({{}, 3.5});  // loops: 0.5 s in
    EXPECT_TRUE(t.translation.get().isApprox(Vec3f(1, 0, 0)));

    anim.loop.setValue(false);
    anim.interpolation.set("step");
    scene.prepare({});
    scene.update({{}, 0.99});
    EXPECT_TRUE(t.translation.get().isApprox(Vec3f(0, 0, 0), 1e-6F) ||
                t.translation.get().norm() < 1e-6F);
    scene.update({{}, 1.0});
    EXPECT_TRUE(t.translation.get().isApprox(Vec3f(2, 0, 0)));
    scene.update({{}, 10.0});
    EXPECT_TRUE(t.translation.get().isApprox(Vec3f(2, 4, 0)));
}

TEST(SceneKeyframes, BadKeyListsAreRejected) {
    PoseAnimator anim;
    anim.times.set("0 1");
    anim.translations.set("0 0 0 1 1");
    EXPECT_THROW(anim.prepare({}), Error);
    anim.translations.set("0 0 0 1 1 1");
    anim.times.set("1 0");
    EXPECT_THROW(anim.prepare({}), Error);
    anim.times.set("0 1");
    EXPECT_NO_THROW(anim.prepare({}));
}

// ---- the scene file -----------------------------------------------------

TEST(SceneFile, TheExampleLoadsAndDrawsWhatTheMarkersShow) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto scene = loadSceneFile(kScenes / "markers.xml", context160());
    ASSERT_NE(scene->find("marker4"), nullptr);
    EXPECT_EQ(scene->find("marker4")->typeName(), "Marker");
    EXPECT_EQ(scene->connectionCount(), 4U);

    DrawList list;
    std::vector<SceneText> texts;
    scene->update({});
    scene->render(list, &texts);
    EXPECT_TRUE(list.items.empty());
    EXPECT_TRUE(texts.empty());

    const std::vector<Detection> both{detection(4, Vec3(-0.05, 0, 0.5)),
                                      detection(5, Vec3(0.06, 0, 0.5))};
    scene->update({both, 0.5});
    scene->render(list, &texts);
    ASSERT_EQ(list.items.size(), 2U);  // the cube, the glTF box
    EXPECT_NE(list.items[0].material.texture, nullptr);
    EXPECT_FLOAT_EQ(list.items[0].material.diffuse.x(), 1.0F);
    // The cube stands on marker 4: its centre 3 cm out of the face.
    const Vec3f centre = translationOf(list.items[0].modelView);
    EXPECT_TRUE(centre.isApprox(Vec3f(-0.05F, 0, 0.47F), 1e-5F)) << centre.transpose();
    ASSERT_EQ(texts.size(), 1U);
    EXPECT_EQ(texts[0].text, "marker 4");
    ASSERT_TRUE(list.projection.has_value());
    EXPECT_TRUE(list.projection->isApprox(projectionFor(camera160(), 160, 120, {0.01F, 10.0F})));
}

TEST(SceneFile, NothingIsAllocatedPerFrame) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto scene = loadSceneFile(kScenes / "markers.xml", context160());
    std::vector<Detection> both{detection(4, Vec3(-0.05, 0, 0.5)),
                                detection(5, Vec3(0.06, 0, 0.5))};
    DrawList list;
    std::vector<SceneText> texts;
    texts.reserve(8);
    scene->update({both, 0});
    scene->render(list, &texts);
    test::startCountingAllocations();
    for (int frame = 1; frame <= 50; ++frame) {
        both[frame % 2].markerToCamera.t.x() += 0.001;
        // Every third frame marker 5 is lost, so switches flip too.
        const std::span<const Detection> seen =
            frame % 3 == 0 ? std::span<const Detection>(both).first(1) : both;
        scene->update({seen, frame / 30.0});
        scene->render(list, &texts);
    }
    const long allocations = test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0);
    EXPECT_EQ(list.items.size(), 2U);
}

/// The message of loading `name`, which must fail.
std::string errorOf(const std::string& name) {
    try {
        (void)loadSceneFile(kScenes / name, context160());
    } catch (const Error& e) {
        return e.what();
    }
    return "(loaded without error)";
}

std::string at(const std::string& name, int line) {
    return (kScenes / name).string() + ":" + std::to_string(line) + ": ";
}

TEST(SceneFileErrors, EachNamesFileLineAndReason) {
    struct Case {
        const char* file;
        int line;
        const char* reason;
    };
    const Case cases[] = {
        {"bad_unknown_node.xml", 4, "unknown node <Cuboid> (known: Billboard, Camera"},
        {"bad_unknown_field.xml", 4, "<Cube> has no field \"sise\" (fields: size)"},
        {"bad_field_value.xml", 2,
         "<Transform> field translation: expected 3 numbers (x y z), got \"0 0 one\""},
        {"bad_dangling_use.xml", 6, "USE of \"rihgt\": no node has DEF=\"rihgt\""},
        {"bad_dangling_connection.xml", 6,
         "connection from \"marker9.pose\": no node has DEF=\"marker9\""},
        {"bad_connection_field.xml", 4,
         "connection from \"marker4.position\": <Marker> has no field \"position\" (fields: id, "
         "family, pose, visible)"},
        {"bad_connection_type.xml", 5,
         "connection marker4.pose -> lift.translation: cannot connect matrix field pose to vec3 "
         "field translation"},
        {"bad_missing_gltf.xml", 4, "<Gltf>: glTF file \"no_such_model.gltf\" not found"},
        {"bad_xml.xml", 4, "not well-formed XML: Start-end tags mismatch"},
        {"bad_cycle.xml", 2, "<Separator> \"loop\" contains itself"},
    };
    for (const Case& c : cases) {
        const std::string message = errorOf(c.file);
        EXPECT_EQ(message.rfind(at(c.file, c.line) + c.reason, 0), 0U)
            << c.file << ": got\n  " << message << "\nwanted it to start with\n  "
            << at(c.file, c.line) << c.reason;
    }
}

TEST(SceneFileErrors, MoreMistakesInline) {
    const auto errorIn = [](std::string_view xml) {
        try {
            (void)loadSceneText(xml, "inline.xml", context160());
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("(loaded)");
    };
    EXPECT_EQ(errorIn("<Scenery/>"),
              "inline.xml:1: the root element is <Scenery>, expected <Scene>");
    EXPECT_EQ(errorIn("<Scene>\n<Cube>\n<Cube/>\n</Cube>\n</Scene>"),
              "inline.xml:3: <Cube> is not a group and cannot hold <Cube> (groups: Group, "
              "Separator, Switch, Billboard)");
    EXPECT_EQ(errorIn("<Scene>\n<Cube DEF=\"a\"/>\n<Cube DEF=\"a\"/>\n</Scene>"),
              "inline.xml:3: DEF \"a\" is already used on line 2");
    EXPECT_EQ(errorIn("<Scene>\n\n<Connect from=\"a\" to=\"b.c\"/>\n</Scene>"),
              "inline.xml:3: connection from \"a\": expected NODE.FIELD (a DEF name and one of "
              "its fields)");
    EXPECT_EQ(errorIn("<Scene>\n<Sphere slices=\"2\"/>\n</Scene>"),
              "inline.xml:2: <Sphere>: slices must be 3..1024 and stacks 2..1024, got 2 and 8");
    EXPECT_EQ(
        errorIn("<Scene><Marker family=\"tag99\"/></Scene>").rfind("inline.xml:1: <Marker>: ", 0),
        0U);
    EXPECT_EQ(errorIn("<Scene>\n  some words\n</Scene>"),
              "inline.xml:1: unexpected text \"\n  some words\n\": fields are attributes "
              "(name=\"value\")");
    // Deep nesting is refused before it can exhaust the stack.
    std::string deep = "<Scene>\n";
    for (int i = 0; i < 300; ++i) deep += "<Group>\n";
    for (int i = 0; i < 300; ++i) deep += "</Group>";
    deep += "</Scene>";
    EXPECT_EQ(errorIn(deep), "inline.xml:257: nodes nested deeper than 256 levels");
    // A calibration-less scene cannot use the calibration camera.
    try {
        (void)loadSceneText("<Scene>\n<Camera/>\n</Scene>", "inline.xml", {std::nullopt, 160, 120});
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).rfind("inline.xml:2: <Camera>: projection \"calibration\" "
                                              "needs a camera calibration",
                                              0),
                  0U)
            << e.what();
    }
    EXPECT_EQ(
        errorOf("no_such_scene.xml")
            .rfind((kScenes / "no_such_scene.xml").string() + ": cannot open scene file: ", 0),
        0U);
}

// ---- glTF ---------------------------------------------------------------

TEST(SceneGltf, MeshesTexturesAndMaterialsAreRead) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto content = GltfContent::load(kScenes / "box.gltf");
    ASSERT_EQ(content->meshes().size(), 1U);
    const Mesh& mesh = content->meshes()[0];
    EXPECT_EQ(mesh.vertices.size(), 24U);
    EXPECT_EQ(mesh.indices.size(), 36U);
    EXPECT_EQ(content->triangleCount(), 12U);
    // The +z face's first corner (make_box_gltf.py): (-0.5, -0.5, 0.5), uv (0, 1).
    EXPECT_EQ(mesh.vertices[0].position, Vec3f(-0.5F, -0.5F, 0.5F));
    EXPECT_EQ(mesh.vertices[0].normal, Vec3f(0, 0, 1));
    EXPECT_EQ(mesh.vertices[0].uv, Vec2f(0, 1));
    // Counter-clockwise seen from outside.
    const Vec3f& a = mesh.vertices[mesh.indices[0]].position;
    const Vec3f& b = mesh.vertices[mesh.indices[1]].position;
    const Vec3f& c = mesh.vertices[mesh.indices[2]].position;
    EXPECT_GT((b - a).cross(c - a).dot(mesh.vertices[mesh.indices[0]].normal), 0.0F);

    ASSERT_EQ(content->textures().size(), 1U);
    const Texture& t = content->textures()[0];
    ASSERT_EQ(t.width, 4);
    ASSERT_EQ(t.height, 4);
    EXPECT_EQ(t.texels[0], 0xFFFF0000U);   // top-left red
    EXPECT_EQ(t.texels[3], 0xFF00FF00U);   // top-right green
    EXPECT_EQ(t.texels[12], 0xFF0000FFU);  // bottom-left blue
    EXPECT_EQ(t.texels[15], 0xFFFFFFFFU);
    ASSERT_EQ(content->materials().size(), 1U);
    EXPECT_EQ(content->materials()[0].texture, 0);
    EXPECT_EQ(content->nodes().size(), 2U);
}

TEST(SceneGltf, NodeAnimationsAreSampledLinearSlerpAndStep) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    auto content = GltfContent::load(kScenes / "box.gltf");
    ASSERT_EQ(content->animations().size(), 2U);
    EXPECT_EQ(content->selectAnimation(""), 0);
    EXPECT_EQ(content->selectAnimation("bounce"), 1);
    EXPECT_EQ(content->selectAnimation("1"), 1);
    EXPECT_EQ(content->selectAnimation("none"), -1);
    EXPECT_THROW(content->selectAnimation("2"), Error);
    EXPECT_THROW(content->selectAnimation("walk"), Error);
    EXPECT_FLOAT_EQ(content->animations()[0].duration, 2.0F);

    content->animate(0, 0.5F);
    const Mat4f pivot = content->localMatrix(0);
    EXPECT_TRUE(translationOf(pivot).isApprox(Vec3f(0.5F, 0, 0)));
    // Rotation 0 -> 90 degrees about y over 2 s: 22.5 degrees at 0.5 s.
    const Eigen::AngleAxisf turn(Eigen::Matrix3f(linearOf(pivot)));
    EXPECT_NEAR(turn.angle(), std::numbers::pi_v<float> / 8, 1e-5F);
    EXPECT_TRUE(turn.axis().isApprox(Vec3f::UnitY(), 1e-4F));
    EXPECT_FLOAT_EQ(content->localMatrix(1)(0, 0), 1.0F);  // scale steps at 1 s
    content->animate(0, 1.5F);
    EXPECT_TRUE(translationOf(content->localMatrix(0)).isApprox(Vec3f(1, 1, 0)));
    EXPECT_FLOAT_EQ(content->localMatrix(1)(0, 0), 2.0F);
    content->animate(-1, 1.5F);  // the rest pose
    EXPECT_EQ(content->localMatrix(0), Mat4f::Identity());
}

TEST(SceneGltf, TheNodePlaysItsAnimationByFrameTime) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto scene = loadSceneText(
        "<Scene><Gltf DEF=\"box\" file=\"box.gltf\" animation=\"bounce\" speed=\"0.5\"/></Scene>",
        kScenes / "inline.xml", context160());
    DrawList list;
    scene->update({{}, 1.0});  // half speed: 0.5 s into "bounce"
    scene->render(list);
    ASSERT_EQ(list.items.size(), 1U);
    EXPECT_TRUE(translationOf(list.items[0].modelView).isApprox(Vec3f(0, 0.5F, 0)));
    ASSERT_NE(list.items[0].material.texture, nullptr);
    EXPECT_EQ(list.items[0].material.texture->width, 4);
    scene->update({{}, 3.0});  // loops: 0.5 s again
    scene->render(list);
    EXPECT_TRUE(translationOf(list.items[0].modelView).isApprox(Vec3f(0, 0.5F, 0)));
    static_cast<GltfNode*>(scene->find("box"))->play.setValue(false);
    scene->update({{}, 1.0});
    scene->render(list);
    EXPECT_TRUE(translationOf(list.items[0].modelView).isZero());
}

TEST(SceneGltf, BrokenFilesSayWhatIsWrong) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto dir = std::filesystem::path(MARQ_GENERATED_DIR) / "scene_test";
    std::filesystem::create_directories(dir);
    {
        std::ofstream(dir / "broken.gltf") << "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
        std::ofstream(dir / "broken.xml")
            << "<Scene>\n\n  <Gltf file=\"broken.gltf\"/>\n</Scene>\n";
    }
    try {
        (void)loadSceneFile(dir / "broken.xml", context160());
        FAIL() << "loaded a truncated glTF";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind((dir / "broken.xml").string() +
                                    ":3: <Gltf>: " + (dir / "broken.gltf").string() +
                                    ": not a readable glTF 2.0 file",
                                0),
                  0U)
            << message;
    }
}

}  // namespace
}  // namespace marq::gfx::scene
