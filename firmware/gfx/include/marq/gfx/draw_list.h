#pragma once
/// \file
/// What a backend draws for the 3D scene: meshes with a model-view transform
/// and a material, one directional light and the camera's projection. Built
/// by the scene code (marker cubes now, the scene graph later) and rendered
/// by every backend alike, so software and GL pictures can be compared.
///
/// Frames: the eye frame is OpenCV's camera frame (x right, y down, z
/// forward, metres). Meshes are right-handed with counter-clockwise front
/// faces (glTF's convention).

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include "marq/base/camera_model.h"

namespace marq::gfx {

using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec4f = Eigen::Vector4f;
using Mat4f = Eigen::Matrix4f;

struct Vertex {
    Vec3f position = Vec3f::Zero();
    Vec3f normal = Vec3f::UnitZ();
    Vec2f uv = Vec2f::Zero();  ///< [0,1]^2, v down the image (glTF)
};

/// Who a Mesh or Texture is, for backends that keep GPU copies: a
/// process-unique id (a new one for every construction, copy and assignment,
/// so two objects never share one even at the same address) and a revision
/// the owner bumps after changing the content in place (animated vertices).
class ContentStamp {
public:
    ContentStamp() noexcept : id_(nextId()) {}
    ContentStamp(const ContentStamp& /*other*/) noexcept : id_(nextId()) {}
    ContentStamp(ContentStamp&& other) noexcept : id_(nextId()) { other.renew(); }
    ContentStamp& operator=(const ContentStamp& other) noexcept {
        if (this != &other) renew();
        return *this;
    }
    ContentStamp& operator=(ContentStamp&& other) noexcept {
        if (this != &other) {
            renew();
            other.renew();
        }
        return *this;
    }
    ~ContentStamp() = default;

    std::uint64_t id() const { return id_; }
    std::uint64_t revision() const { return revision_; }
    /// Call after changing the content in place.
    void bump() { ++revision_; }

private:
    static std::uint64_t nextId() noexcept {
        static std::atomic<std::uint64_t> next{1};
        return next.fetch_add(1, std::memory_order_relaxed);
    }
    void renew() noexcept {
        id_ = nextId();
        revision_ = 0;
    }

    std::uint64_t id_;
    std::uint64_t revision_ = 0;
};

struct Mesh {
    std::vector<Vertex> vertices;
    std::vector<std::uint32_t> indices;  ///< triangles, three per face
    ContentStamp stamp;                  ///< bump() after editing vertices or indices
};

/// Straight (not premultiplied) RGBA, 8 bits per channel, 0xAARRGGBB.
using Argb = std::uint32_t;

struct Texture {
    int width = 0;
    int height = 0;
    std::vector<Argb> texels;  ///< row-major, top row first
    ContentStamp stamp;        ///< bump() after editing the texels or the size
};

struct Material {
    Vec4f diffuse{1, 1, 1, 1};         ///< RGBA in [0,1]; alpha < 1 blends
    float ambient = 0.25F;             ///< light that reaches faces turned away
    const Texture* texture = nullptr;  ///< borrowed; multiplies diffuse
};

struct DirectionalLight {
    /// Unit vector in the eye frame pointing from the surface towards the
    /// light.
    Vec3f towardsLight = Vec3f(0, 0, -1);
    float intensity = 1.0F;
};

struct DrawItem {
    const Mesh* mesh = nullptr;  ///< borrowed; must outlive the draw
    Mat4f modelView = Mat4f::Identity();
    Material material;
};

/// Reserve items once; a backend keeps no pointer into it after the draw.
struct DrawList {
    std::vector<DrawItem> items;
    DirectionalLight light;
    /// Eye frame -> clip (NDC y down, as projectionFor) when the content
    /// brings its own camera (a scene graph's Camera node); otherwise the
    /// backend's projection from the calibration is used.
    std::optional<Mat4f> projection;
};

/// Near and far plane distances of the scene's projection, metres.
struct DepthRange {
    float nearM = 0.01F;
    float farM = 100.0F;
};

/// Eye frame -> clip coordinates for a picture of width x height whose pixel
/// (0,0) is the top-left one (rows go down in memory and in NDC y). The
/// camera's distortion is ignored (the video is shown as captured).
Mat4f projectionFor(const CameraModel& camera, int width, int height, DepthRange depth = {});

/// Light applied per vertex, the same for every backend: diffuse *
/// (ambient + (1 - ambient) * intensity * max(0, n.l)), clamped to [0,1].
inline float lambert(const Vec3f& normalEye, const DirectionalLight& light, float ambient) {
    const float diffuse = std::max(0.0F, normalEye.dot(light.towardsLight)) * light.intensity;
    return std::min(1.0F, ambient + (1.0F - ambient) * diffuse);
}

}  // namespace marq::gfx
