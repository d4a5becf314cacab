// The built-in nodes' effect on the traversal.
#include "marq/gfx/scene_nodes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "marq/base/error.h"
#include "marq/gfx/primitives.h"

namespace marq::gfx::scene {
namespace {

void pushItem(RenderState& state, const Mesh& mesh, const Mat4f& modelView) {
    if (state.list == nullptr) return;
    DrawItem item;
    item.mesh = &mesh;
    item.modelView = modelView;
    item.material = state.material;
    state.list->items.push_back(item);
}

Argb toArgb(const Vec4f& rgba) {
    const auto channel = [](float c, int shift) {
        return static_cast<Argb>(std::lround(std::clamp(c, 0.0F, 1.0F) * 255.0F)) << shift;
    };
    return channel(rgba.w(), 24) | channel(rgba.x(), 16) | channel(rgba.y(), 8) |
           channel(rgba.z(), 0);
}

void requirePositive(const FloatField& field) {
    if (!(field.get() > 0.0F)) {
        throw Error("field " + field.name() + " must be > 0, got " + field.text());
    }
}

}  // namespace

void Separator::render(RenderState& state) const {
    const Mat4f modelView = state.modelView;
    const Material material = state.material;
    renderChildren(state);
    state.modelView = modelView;
    state.material = material;
}

void Switch::render(RenderState& state) const {
    const int which = whichChild.get();
    const auto kids = children();
    const Mat4f modelView = state.modelView;
    const Material material = state.material;
    if (which == kAll) {
        renderChildren(state);
    } else if (which >= 0 && static_cast<std::size_t>(which) < kids.size()) {
        kids[static_cast<std::size_t>(which)]->render(state);
    }
    state.modelView = modelView;
    state.material = material;
}

Mat4f Transform::matrix() const {
    // Versions only grow, so their sum changes whenever one field does.
    const std::uint64_t version = translation.version() + rotation.version() + scale.version();
    if (version != cachedVersion_) {
        Eigen::Affine3f m = Eigen::Translation3f(translation.get()) * rotation.get().normalized() *
                            Eigen::Scaling(scale.get());
        cached_ = m.matrix();
        cachedVersion_ = version;
    }
    return cached_;
}

void Transform::render(RenderState& state) const { state.modelView = state.modelView * matrix(); }

void MatrixTransform::render(RenderState& state) const {
    state.modelView = state.modelView * matrix.get();
}

void MaterialNode::prepare(const PrepareContext& /*context*/) {
    if (ambient.get() < 0.0F || ambient.get() > 1.0F) {
        throw Error("field ambient must be in [0,1], got " + ambient.text());
    }
    if (texture.selectedName() == "checker" && checker_.width == 0) checker_ = checkerTexture(64);
}

void MaterialNode::render(RenderState& state) const {
    state.material.diffuse = diffuse.get();
    state.material.ambient = ambient.get();
    state.material.texture = checker_.width > 0 && texture.get() == 1 ? &checker_ : nullptr;
}

void DirectionalLightNode::render(RenderState& state) const {
    if (state.list == nullptr) return;
    const Vec3f travel = state.modelView.topLeftCorner<3, 3>() * direction.get();
    if (travel.norm() < 1e-9F) return;
    state.list->light.towardsLight = -travel.normalized();
    state.list->light.intensity = intensity.get();
}

void CameraNode::prepare(const PrepareContext& context) {
    requirePositive(nearM);
    if (!(farM.get() > nearM.get())) {
        throw Error("field far (" + farM.text() + ") must be larger than near (" + nearM.text() +
                    ")");
    }
    if (projectionType.selectedName() == "perspective" &&
        !(fovY.get() > 0.0F && fovY.get() < std::numbers::pi_v<float>)) {
        throw Error("field fovY must be in (0, pi) radians, got " + fovY.text());
    }
    if (projectionType.selectedName() == "calibration" &&
        (context.context == nullptr || !context.context->camera)) {
        throw Error(
            "projection \"calibration\" needs a camera calibration and none is configured (use "
            "projection=\"perspective\" with fovY)");
    }
}

Mat4f CameraNode::projection(const SceneContext& context) const {
    if (context.width <= 0 || context.height <= 0) {
        throw Error("the scene has no output size for its camera");
    }
    const DepthRange depth{nearM.get(), farM.get()};
    if (projectionType.selectedName() == "calibration") {
        if (!context.camera) throw Error("projection \"calibration\" needs a camera calibration");
        return projectionFor(*context.camera, context.width, context.height, depth);
    }
    // A pinhole with the principal point in the picture's centre.
    CameraModel pinhole;
    pinhole.width = context.width;
    pinhole.height = context.height;
    pinhole.fy = context.height / (2.0 * std::tan(fovY.get() / 2.0));
    pinhole.fx = pinhole.fy;
    pinhole.cx = (context.width - 1) / 2.0;
    pinhole.cy = (context.height - 1) / 2.0;
    return projectionFor(pinhole, context.width, context.height, depth);
}

void CameraNode::render(RenderState& state) const {
    if (state.context == nullptr || state.context->width <= 0) return;
    const Mat4f p = projection(*state.context);
    state.projection = p;
    if (state.list != nullptr) state.list->projection = p;
}

CubeNode::CubeNode() : mesh_(unitCube()) {}

void CubeNode::render(RenderState& state) const {
    pushItem(state, mesh_, state.modelView * Eigen::Affine3f(Eigen::Scaling(size.get())).matrix());
}

void SphereNode::prepare(const PrepareContext& /*context*/) {
    requirePositive(radius);
    if (slices.get() < 3 || stacks.get() < 2 || slices.get() > 1024 || stacks.get() > 1024) {
        throw Error("slices must be 3..1024 and stacks 2..1024, got " + slices.text() + " and " +
                    stacks.text());
    }
    mesh_ = uvSphere(slices.get(), stacks.get());
}

void SphereNode::render(RenderState& state) const {
    pushItem(state, mesh_,
             state.modelView * Eigen::Affine3f(Eigen::Scaling(radius.get())).matrix());
}

void Billboard::render(RenderState& state) const {
    const Mat4f modelView = state.modelView;
    const Eigen::Matrix3f linear = modelView.topLeftCorner<3, 3>();
    // Eye x right, y down, z forward: facing the viewer with y up on the
    // picture means y and z flipped.
    state.modelView.topLeftCorner<3, 3>() =
        Vec3f(linear.col(0).norm(), -linear.col(1).norm(), -linear.col(2).norm()).asDiagonal();
    renderChildren(state);
    state.modelView = modelView;
}

void TextNode::render(RenderState& state) const {
    if (state.texts == nullptr || !state.projection) return;
    const Vec4f anchor = state.modelView.col(3);
    if (anchor.z() <= 0.0F) return;  // behind the camera
    const Vec4f clip = *state.projection * anchor;
    const float w = static_cast<float>(state.context->width);
    const float h = static_cast<float>(state.context->height);
    SceneText text;
    text.text = string.get();
    text.pixel = Vec2f((clip.x() / clip.w() + 1.0F) * w / 2.0F - 0.5F,
                       (clip.y() / clip.w() + 1.0F) * h / 2.0F - 0.5F);
    text.depthM = anchor.z();
    text.heightPx = heightPx.get();
    text.color = toArgb(color.get());
    state.texts->push_back(text);
}

void MarkerNode::prepare(const PrepareContext& /*context*/) {
    family_.reset();
    if (!family.get().empty()) family_ = parseFamily(family.get());
}

void MarkerNode::update(const FrameInput& frame) {
    for (const Detection& d : frame.detections) {
        if (d.id != id.get() || !d.hasPose || (family_ && d.family != *family_)) continue;
        Mat4f m = Mat4f::Identity();
        m.topLeftCorner<3, 3>() = d.markerToCamera.R.cast<float>();
        m.topRightCorner<3, 1>() = d.markerToCamera.t.cast<float>();
        pose.setValue(m);
        if (!visible.get()) visible.setValue(true);
        return;
    }
    if (visible.get()) visible.setValue(false);
}

void PoseAnimator::prepare(const PrepareContext& /*context*/) {
    const std::size_t keys = times.get().size();
    const auto checkCount = [keys](const FloatListField& list, std::size_t per) {
        if (!list.get().empty() && list.get().size() != keys * per) {
            throw Error("field " + list.name() + " has " + std::to_string(list.get().size()) +
                        " numbers, expected " + std::to_string(per) + " per key x " +
                        std::to_string(keys) + " keys");
        }
    };
    if (keys == 0) throw Error("field times is empty: an animation needs at least one key");
    checkCount(translations, 3);
    checkCount(rotations, 4);
    const auto interp =
        interpolation.selectedName() == "step" ? Interpolation::Step : Interpolation::Linear;
    translationKeys_ = {};
    rotationKeys_ = {};
    const auto& t = translations.get();
    if (!t.empty()) {
        translationKeys_.times = times.get();
        translationKeys_.interpolation = interp;
        for (std::size_t k = 0; k < keys; ++k) {
            translationKeys_.values.emplace_back(t[3 * k], t[3 * k + 1], t[3 * k + 2], 0.0F);
        }
        checkTrack(translationKeys_, "PoseAnimator");
    }
    const auto& r = rotations.get();
    if (!r.empty()) {
        rotationKeys_.times = times.get();
        rotationKeys_.interpolation = interp;
        for (std::size_t k = 0; k < keys; ++k) {
            const Vec3f axis(r[4 * k], r[4 * k + 1], r[4 * k + 2]);
            const Quatf q = axis.norm() < 1e-6F
                                ? Quatf::Identity()
                                : Quatf(Eigen::AngleAxisf(r[4 * k + 3], axis.normalized()));
            rotationKeys_.values.emplace_back(q.x(), q.y(), q.z(), q.w());
        }
        checkTrack(rotationKeys_, "PoseAnimator");
    }
    checkTrack({.times = times.get(), .values = std::vector<Vec4f>(keys), .interpolation = interp},
               "PoseAnimator");
}

void PoseAnimator::update(const FrameInput& frame) {
    const float duration = times.get().empty() ? 0.0F : times.get().back();
    const float t = animationTime(frame.timeS * speed.get(), duration, loop.get());
    if (!translationKeys_.empty()) {
        const Vec3f value = sampleVec3(translationKeys_, t);
        if (value != translation.get()) translation.setValue(value);
    }
    if (!rotationKeys_.empty()) {
        const Quatf value = sampleRotation(rotationKeys_, t);
        if (value.coeffs() != rotation.get().coeffs()) rotation.setValue(value);
    }
}

}  // namespace marq::gfx::scene
