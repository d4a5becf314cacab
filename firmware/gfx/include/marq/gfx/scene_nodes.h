#pragma once
/// \file
/// The built-in scene graph nodes (docs/scene.md has the field reference).
/// The root's frame is the eye frame: OpenCV's camera frame (x right, y
/// down, z forward, metres), the frame marker poses are given in.

#include <memory>
#include <string>
#include <vector>

#include "marq/gfx/keyframes.h"
#include "marq/gfx/scene_graph.h"

namespace marq::gfx::scene {

/// Renders its children in order; state changes leak to what follows.
class Group : public Node {
public:
    std::string_view typeName() const override { return "Group"; }
    bool isGroup() const override { return true; }
};

/// Like Group, but transform, material, light and camera changes inside it
/// are undone after it (StbSG's separator).
class Separator : public Node {
public:
    std::string_view typeName() const override { return "Separator"; }
    bool isGroup() const override { return true; }
    void render(RenderState& state) const override;
};

/// Renders one child (whichChild, from 0), none (-1) or all (-2); separates
/// like Separator.
class Switch : public Node {
public:
    static constexpr int kNone = -1;
    static constexpr int kAll = -2;
    std::string_view typeName() const override { return "Switch"; }
    bool isGroup() const override { return true; }
    void render(RenderState& state) const override;

    IntField whichChild{*this, "whichChild", 0};
};

/// translation * rotation * scale, multiplied onto the current transform.
/// The matrix is recomputed only when a field changed.
class Transform : public Node {
public:
    std::string_view typeName() const override { return "Transform"; }
    void render(RenderState& state) const override;
    Mat4f matrix() const;

    Vec3Field translation{*this, "translation", Vec3f::Zero()};
    RotationField rotation{*this, "rotation", Quatf::Identity()};
    Vec3Field scale{*this, "scale", Vec3f::Ones()};

private:
    mutable Mat4f cached_ = Mat4f::Identity();
    mutable std::uint64_t cachedVersion_ = ~std::uint64_t{0};
};

/// A full matrix multiplied onto the current transform; the usual target of
/// a marker's pose.
class MatrixTransform : public Node {
public:
    std::string_view typeName() const override { return "MatrixTransform"; }
    void render(RenderState& state) const override;

    MatrixField matrix{*this, "matrix", Mat4f::Identity()};
};

/// Sets the material of the meshes that follow.
class MaterialNode : public Node {
public:
    std::string_view typeName() const override { return "Material"; }
    void prepare(const PrepareContext& context) override;
    void render(RenderState& state) const override;

    ColorField diffuse{*this, "diffuse", Vec4f(0.8F, 0.8F, 0.8F, 1.0F)};
    FloatField ambient{*this, "ambient", 0.25F};
    /// "none" or "checker" (the 8x8 checker of the marker cubes). Textures
    /// of real content come with glTF.
    EnumField texture{*this, "texture", {"none", "checker"}};

private:
    Texture checker_;
};

/// The one light of the frame; the last one traversed wins. `direction` is
/// the direction the light travels, in the current frame.
class DirectionalLightNode : public Node {
public:
    std::string_view typeName() const override { return "DirectionalLight"; }
    void render(RenderState& state) const override;

    Vec3Field direction{*this, "direction", Vec3f(0, 0, 1)};
    FloatField intensity{*this, "intensity", 1.0F};
};

/// The projection for what follows. "calibration": the camera model's
/// intrinsics at the output size, off-axis where the principal point is off
/// centre, so content lines up with the video. "perspective": a symmetric
/// frustum of vertical field of view fovY (radians), for scenes without a
/// calibration. The camera sits at the eye frame's origin.
class CameraNode : public Node {
public:
    std::string_view typeName() const override { return "Camera"; }
    void prepare(const PrepareContext& context) override;
    void render(RenderState& state) const override;
    /// The projection at the scene's output size; throws marq::Error when the
    /// calibration is asked for and the scene has none.
    Mat4f projection(const SceneContext& context) const;

    EnumField projectionType{*this, "projection", {"calibration", "perspective"}};
    FloatField fovY{*this, "fovY", 0.8F};
    FloatField nearM{*this, "near", 0.01F};
    FloatField farM{*this, "far", 100.0F};
};

/// A cube of edge `size` centred on the origin.
class CubeNode : public Node {
public:
    CubeNode();
    std::string_view typeName() const override { return "Cube"; }
    void render(RenderState& state) const override;

    FloatField size{*this, "size", 1.0F};

private:
    Mesh mesh_;
};

/// A sphere of `radius` with slices x stacks quads.
class SphereNode : public Node {
public:
    std::string_view typeName() const override { return "Sphere"; }
    void prepare(const PrepareContext& context) override;
    void render(RenderState& state) const override;

    FloatField radius{*this, "radius", 1.0F};
    IntField slices{*this, "slices", 16};
    IntField stacks{*this, "stacks", 8};

private:
    Mesh mesh_;
};

/// Turns its children to face the camera: their x axis stays right and y
/// up on the picture, z towards the viewer; position and scale are kept.
class Billboard : public Node {
public:
    std::string_view typeName() const override { return "Billboard"; }
    bool isGroup() const override { return true; }
    void render(RenderState& state) const override;
};

/// Text at the current origin, for the 2D widget layer (drawn by it; the
/// traversal reports where: SceneText).
class TextNode : public Node {
public:
    std::string_view typeName() const override { return "Text"; }
    void render(RenderState& state) const override;

    StringField string{*this, "string", ""};
    FloatField heightPx{*this, "height", 16.0F};
    ColorField color{*this, "color", Vec4f(1, 1, 1, 1)};
};

/// A tracked marker (StbSG's marker tracker node): each frame `pose`
/// (marker to camera) and `visible` come from the detection with this id
/// (and family, when set). The pose keeps its last value while the marker
/// is not seen.
class MarkerNode : public Node {
public:
    std::string_view typeName() const override { return "Marker"; }
    void prepare(const PrepareContext& context) override;
    bool wantsUpdate() const override { return true; }
    void update(const FrameInput& frame) override;

    IntField id{*this, "id", 0};
    /// Empty: any family.
    StringField family{*this, "family", ""};
    MatrixField pose{*this, "pose", Mat4f::Identity()};
    BoolField visible{*this, "visible", false};

private:
    std::optional<MarkerFamily> family_;
};

/// Keyframe animation of a pose (StbSG's SgPoseAnimator): keys at `times`
/// (seconds, increasing), `translations` three numbers per key, `rotations`
/// four per key (axis-angle, slerped), either list may be empty. The
/// outputs `translation` and `rotation` are meant to be connected into a
/// Transform.
class PoseAnimator : public Node {
public:
    std::string_view typeName() const override { return "PoseAnimator"; }
    void prepare(const PrepareContext& context) override;
    bool wantsUpdate() const override { return true; }
    void update(const FrameInput& frame) override;

    FloatListField times{*this, "times", {}};
    FloatListField translations{*this, "translations", {}};
    FloatListField rotations{*this, "rotations", {}};
    EnumField interpolation{*this, "interpolation", {"linear", "step"}};
    BoolField loop{*this, "loop", true};
    FloatField speed{*this, "speed", 1.0F};
    Vec3Field translation{*this, "translation", Vec3f::Zero()};
    RotationField rotation{*this, "rotation", Quatf::Identity()};

private:
    KeyframeTrack translationKeys_;
    KeyframeTrack rotationKeys_;
};

/// Keyframed morph target weights (vertex animation in a scene file): keys
/// at `times`, `keyWeights` the same number of weights per key (for `cubic`,
/// glTF's in-tangents, values and out-tangents per key). The output
/// `weights` is meant to be connected into a Gltf node's `weights`.
class MorphAnimator : public Node {
public:
    std::string_view typeName() const override { return "MorphAnimator"; }
    void prepare(const PrepareContext& context) override;
    bool wantsUpdate() const override { return true; }
    void update(const FrameInput& frame) override;

    FloatListField times{*this, "times", {}};
    FloatListField keyWeights{*this, "keyWeights", {}};
    EnumField interpolation{*this, "interpolation", {"linear", "step", "cubic"}};
    BoolField loop{*this, "loop", true};
    FloatField speed{*this, "speed", 1.0F};
    FloatListField weights{*this, "weights", {}};

private:
    WeightsTrack track_;
    std::vector<float> sampled_;
};

class GltfContent;

/// A glTF 2.0 file (.gltf or .glb): its default scene's meshes (positions,
/// normals, UVs, indices; base colour factor and texture) under its node
/// hierarchy, and one of its animations (translation, rotation, scale
/// keyframes, morph target weights; linear, step and cubic spline) played
/// by the frame time. glTF is y-up; put it under a Transform to stand it on
/// a marker (docs/scene.md).
class GltfNode : public Node {
public:
    GltfNode();
    ~GltfNode() override;
    std::string_view typeName() const override { return "Gltf"; }
    void prepare(const PrepareContext& context) override;
    bool wantsUpdate() const override { return true; }
    void update(const FrameInput& frame) override;
    void render(RenderState& state) const override;

    /// After prepare(): what was loaded.
    const GltfContent* content() const { return content_.get(); }

    StringField file{*this, "file", ""};
    /// An animation's name or index; empty = the first one, "none" = none.
    StringField animation{*this, "animation", ""};
    BoolField play{*this, "play", true};
    BoolField loop{*this, "loop", true};
    FloatField speed{*this, "speed", 1.0F};
    /// Morph target weights that replace the animation's (the first ones of
    /// every morphed mesh); empty: the file's and the animation's weights.
    FloatListField weights{*this, "weights", {}};

private:
    std::unique_ptr<GltfContent> content_;
    int animationIndex_ = -1;
    /// The weights field's version the morph was last evaluated with: a
    /// connection sets the field after update(), so render() catches up.
    mutable std::uint64_t weightsVersion_ = 0;
};

}  // namespace marq::gfx::scene
