#include <array>

#include "marq/gfx/marker_content.h"
#include "marq/gfx/primitives.h"

namespace marq::gfx {
namespace {

// Tints by id so neighbouring cubes are told apart.
constexpr std::array<std::array<float, 3>, 6> kTints = {{{1.0F, 0.55F, 0.1F},
                                                         {0.2F, 0.6F, 1.0F},
                                                         {0.4F, 0.9F, 0.3F},
                                                         {0.9F, 0.3F, 0.7F},
                                                         {1.0F, 0.9F, 0.2F},
                                                         {0.6F, 0.4F, 1.0F}}};

}  // namespace

MarkerScene::MarkerScene(double markerSizeM, std::size_t capacity)
    : markerSizeM_(markerSizeM),
      capacity_(capacity),
      cube_(unitCube()),
      texture_(checkerTexture(64)) {}

void MarkerScene::build(std::span<const Detection> detections, DrawList& list) const {
    list.items.clear();
    if (list.items.capacity() < capacity_) list.items.reserve(capacity_);
    if (!(markerSizeM_ > 0)) return;
    const auto s = static_cast<float>(markerSizeM_);
    // Unit cube -> standing on the marker face: scale by the edge and lift
    // by half an edge along the marker's z (out of the face).
    Mat4f cubeInMarker = Mat4f::Identity();
    cubeInMarker.topLeftCorner<3, 3>() *= s;
    cubeInMarker(2, 3) = s / 2;
    for (const Detection& detection : detections) {
        if (!detection.hasPose || list.items.size() >= capacity_) continue;
        Mat4f markerToCamera = Mat4f::Identity();
        markerToCamera.topLeftCorner<3, 3>() = detection.markerToCamera.R.cast<float>();
        markerToCamera.topRightCorner<3, 1>() = detection.markerToCamera.t.cast<float>();
        DrawItem item;
        item.mesh = &cube_;
        item.modelView = markerToCamera * cubeInMarker;
        const auto& tint = kTints[static_cast<std::size_t>(detection.id) % kTints.size()];
        item.material.diffuse = Vec4f(tint[0], tint[1], tint[2], 1.0F);
        item.material.texture = &texture_;
        list.items.push_back(item);
    }
    // From above-left of the camera, towards the scene.
    list.light.towardsLight = Vec3f(-0.3F, -0.5F, -0.8F).normalized();
    list.light.intensity = 1.0F;
}

}  // namespace marq::gfx
