#include "paint/mesh_renderer.h"

#include <array>
#include <cmath>
#include <cstdint>

namespace marq::gfx::raster {
namespace {

// Triangles are clipped against the near and far planes and a guard band
// four viewports wide, which keeps window coordinates well inside Q4's range
// while the rasterizer's own scissor does the exact cut at the picture edge.
constexpr float kGuardBand = 4.0F;
constexpr int kPlaneCount = 6;
// A triangle clipped by six planes has at most 3 + 6 corners.
constexpr int kMaxPolygon = 3 + kPlaneCount;
// Room for the marker cubes and small models from the start, so the first
// frames do not allocate either.
constexpr std::size_t kInitialVertices = 4096;

// Signed distance to plane p (>= 0 inside) in homogeneous clip space.
float planeDistance(const Vec4f& c, int plane) {
    switch (plane) {
        case 0: return c.z() + c.w();  // near
        case 1: return c.w() - c.z();  // far
        case 2: return kGuardBand * c.w() + c.x();
        case 3: return kGuardBand * c.w() - c.x();
        case 4: return kGuardBand * c.w() + c.y();
        default: return kGuardBand * c.w() - c.y();
    }
}

}  // namespace

MeshRenderer::MeshRenderer(int width, int height)
    : width_(width), height_(height), depth_(width, height), transformed_(kInitialVertices) {}

void MeshRenderer::draw(const FramebufferView& target, const DrawList& list,
                        const Mat4f& projection) {
    trianglesDrawn_ = 0;
    if (list.items.empty()) return;
    if (!depthCleared_) {
        depth_.clear();
        depthCleared_ = true;
    }
    for (const DrawItem& item : list.items) {
        if (item.mesh != nullptr) drawItem(target, item, list, projection);
    }
}

void MeshRenderer::drawItem(const FramebufferView& target, const DrawItem& item,
                            const DrawList& list, const Mat4f& projection) {
    const Mesh& mesh = *item.mesh;
    if (transformed_.size() < mesh.vertices.size()) transformed_.resize(mesh.vertices.size());
    const Mat4f clipFromModel = projection * item.modelView;
    // Rigid transforms with uniform scale (marker poses, the scene graph's
    // transforms): the upper 3x3 turns normals too once renormalized.
    const Eigen::Matrix3f normalMatrix = item.modelView.topLeftCorner<3, 3>();
    const Material& material = item.material;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        const Vertex& vertex = mesh.vertices[i];
        ClipVertex& out = transformed_[i];
        out.clip = clipFromModel * vertex.position.homogeneous();
        const Vec3f normal = (normalMatrix * vertex.normal).normalized();
        const float light = lambert(normal, list.light, material.ambient);
        out.rgba = Vec4f(material.diffuse.x() * light, material.diffuse.y() * light,
                         material.diffuse.z() * light, material.diffuse.w());
        out.uv = vertex.uv;
    }
    const TriangleState state{material.texture,
                              material.diffuse.w() < 1.0F || material.texture != nullptr};
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const std::uint32_t ia = mesh.indices[t], ib = mesh.indices[t + 1],
                            ic = mesh.indices[t + 2];
        if (ia >= mesh.vertices.size() || ib >= mesh.vertices.size() ||
            ic >= mesh.vertices.size()) {
            continue;
        }
        drawClipped(target, transformed_[ia], transformed_[ib], transformed_[ic], state);
    }
}

void MeshRenderer::drawClipped(const FramebufferView& target, const ClipVertex& a,
                               const ClipVertex& b, const ClipVertex& c,
                               const TriangleState& state) {
    std::array<ClipVertex, kMaxPolygon> bufferA{a, b, c};
    std::array<ClipVertex, kMaxPolygon> bufferB;
    ClipVertex* in = bufferA.data();
    ClipVertex* out = bufferB.data();
    int count = 3;
    for (int plane = 0; plane < kPlaneCount; ++plane) {
        float d[kMaxPolygon];
        bool allInside = true;
        bool allOutside = true;
        for (int i = 0; i < count; ++i) {
            d[i] = planeDistance(in[i].clip, plane);
            allInside = allInside && d[i] >= 0;
            allOutside = allOutside && d[i] < 0;
        }
        if (allOutside) return;
        if (allInside) continue;
        // Sutherland–Hodgman against one plane.
        int outCount = 0;
        for (int i = 0; i < count; ++i) {
            const int j = (i + 1) % count;
            if (d[i] >= 0) out[outCount++] = in[i];
            if ((d[i] >= 0) != (d[j] >= 0)) {
                const float s = d[i] / (d[i] - d[j]);
                ClipVertex& v = out[outCount++];
                v.clip = in[i].clip + s * (in[j].clip - in[i].clip);
                v.rgba = in[i].rgba + s * (in[j].rgba - in[i].rgba);
                v.uv = in[i].uv + s * (in[j].uv - in[i].uv);
            }
        }
        std::swap(in, out);
        count = outCount;
        if (count < 3) return;
    }
    rasterize(target, in, count, state);
}

void MeshRenderer::rasterize(const FramebufferView& target, const ClipVertex* polygon, int count,
                             const TriangleState& state) {
    std::array<RasterVertex, kMaxPolygon> window;
    const float halfWidth = static_cast<float>(width_) * 0.5F;
    const float halfHeight = static_cast<float>(height_) * 0.5F;
    for (int i = 0; i < count; ++i) {
        const ClipVertex& v = polygon[i];
        const float invW = 1.0F / v.clip.w();
        RasterVertex& r = window[static_cast<std::size_t>(i)];
        r.x = Q4::fromFloat((v.clip.x() * invW + 1.0F) * halfWidth);
        r.y = Q4::fromFloat((v.clip.y() * invW + 1.0F) * halfHeight);
        r.depth = Q24::fromFloat(std::clamp((v.clip.z() * invW + 1.0F) * 0.5F, 0.0F, 1.0F));
        r.w = Q16::fromFloat(std::min(v.clip.w(), 32000.0F));
        for (std::size_t k = 0; k < 4; ++k) {
            r.rgba[k] = Q12::fromFloat(std::clamp(v.rgba[static_cast<int>(k)], 0.0F, 1.0F));
        }
        r.u = Q12::fromFloat(std::clamp(v.uv.x(), -8.0F, 8.0F));
        r.v = Q12::fromFloat(std::clamp(v.uv.y(), -8.0F, 8.0F));
    }
    // Culling on the snapped positions, exactly: in window coordinates (y
    // down) a counter-clockwise front face has a negative signed area.
    const auto area = [&](const RasterVertex& p, const RasterVertex& q, const RasterVertex& s) {
        return (std::int64_t{q.x.raw} - p.x.raw) * (std::int64_t{s.y.raw} - p.y.raw) -
               (std::int64_t{s.x.raw} - p.x.raw) * (std::int64_t{q.y.raw} - p.y.raw);
    };
    const auto corners = static_cast<std::size_t>(count);
    for (std::size_t i = 1; i + 1 < corners; ++i) {
        const RasterVertex& p = window[0];
        const RasterVertex& q = window[i];
        const RasterVertex& s = window[i + 1];
        if (area(p, q, s) >= 0) continue;
        drawTriangle(target, depth_, p, q, s, state);
        ++trianglesDrawn_;
    }
}

}  // namespace marq::gfx::raster
