// The fixed-point triangle rasterizer and the mesh renderer on small images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "marq/gfx/draw_list.h"
#include "marq/gfx/primitives.h"
#include "paint/mesh_renderer.h"
#include "paint/triangle.h"

namespace marq::gfx::raster {
namespace {

int red(Xrgb c) { return static_cast<int>((c >> 16) & 0xFF); }
int green(Xrgb c) { return static_cast<int>((c >> 8) & 0xFF); }
int blue(Xrgb c) { return static_cast<int>(c & 0xFF); }

RasterVertex vertexAt(double x, double y, double depth = 0.5, double w = 1.0) {
    RasterVertex v;
    v.x = Q4::fromFloat(x);
    v.y = Q4::fromFloat(y);
    v.depth = Q24::fromFloat(depth);
    v.w = Q16::fromFloat(w);
    v.rgba = {Q12::fromInt(1), Q12::fromInt(1), Q12::fromInt(1), Q12::fromInt(1)};
    return v;
}

RasterVertex colored(RasterVertex v, double r, double g, double b, double a = 1.0) {
    v.rgba = {Q12::fromFloat(r), Q12::fromFloat(g), Q12::fromFloat(b), Q12::fromFloat(a)};
    return v;
}

struct Picture {
    Picture(int w, int h) : memory(w, h), depth(w, h), view(memory.view()) {
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) view.at(x, y) = 0;
        }
    }
    long count(Xrgb c) const {
        long n = 0;
        for (int y = 0; y < view.height; ++y) {
            for (int x = 0; x < view.width; ++x) n += view.at(x, y) == c;
        }
        return n;
    }
    MemoryFramebuffer memory;
    DepthBuffer depth;
    FramebufferView view;
};

TEST(Rasterizer, TwoTrianglesCoverARectangleExactlyOnce) {
    // Half-transparent white blended onto black: a pixel covered twice
    // would be brighter than one covered once.
    Picture p(64, 48);
    const TriangleState blend{nullptr, true};
    const auto a = colored(vertexAt(10, 10), 1, 1, 1, 0.5);
    const auto b = colored(vertexAt(50, 10), 1, 1, 1, 0.5);
    const auto c = colored(vertexAt(50, 30), 1, 1, 1, 0.5);
    const auto d = colored(vertexAt(10, 30), 1, 1, 1, 0.5);
    drawTriangle(p.view, p.depth, a, b, c, blend);
    p.depth.clear();
    drawTriangle(p.view, p.depth, a, c, d, blend);
    const Xrgb once = 0x808080;
    EXPECT_EQ(p.count(once), 40 * 20);
    EXPECT_EQ(p.count(0), 64 * 48 - 40 * 20);
    EXPECT_EQ(p.view.at(10, 10), once);
    EXPECT_EQ(p.view.at(49, 29), once);
    EXPECT_EQ(p.view.at(50, 29), 0U);  // right edge excluded
    EXPECT_EQ(p.view.at(49, 30), 0U);  // bottom edge excluded
}

TEST(Rasterizer, FanAroundACentreLeavesNoGapsWithSubpixelVertices) {
    Picture p(64, 64);
    const TriangleState blend{nullptr, true};
    const double cx = 31.3, cy = 30.7;
    const int n = 17;
    for (int i = 0; i < n; ++i) {
        const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
        p.depth.clear();
        drawTriangle(
            p.view, p.depth, colored(vertexAt(cx, cy), 1, 1, 1, 0.5),
            colored(vertexAt(cx + 25.1 * std::cos(a0), cy + 25.1 * std::sin(a0)), 1, 1, 1, 0.5),
            colored(vertexAt(cx + 25.1 * std::cos(a1), cy + 25.1 * std::sin(a1)), 1, 1, 1, 0.5),
            blend);
    }
    // Inside the polygon every pixel is covered exactly once.
    for (int y = 15; y < 46; ++y) {
        for (int x = 16; x < 47; ++x) {
            if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) < 22) {
                ASSERT_EQ(p.view.at(x, y), 0x808080U) << x << "," << y;
            }
        }
    }
    EXPECT_EQ(p.count(0x808080) + p.count(0), 64L * 64);
}

TEST(Rasterizer, NearerTriangleWinsInEitherOrder) {
    for (const bool nearFirst : {true, false}) {
        Picture p(32, 32);
        const auto nearTri = [&] {
            drawTriangle(p.view, p.depth, colored(vertexAt(0, 0, 0.2), 1, 0, 0),
                         colored(vertexAt(32, 0, 0.2), 1, 0, 0),
                         colored(vertexAt(0, 32, 0.2), 1, 0, 0), {});
        };
        const auto farTri = [&] {
            drawTriangle(p.view, p.depth, colored(vertexAt(0, 0, 0.7), 0, 0, 1),
                         colored(vertexAt(32, 0, 0.7), 0, 0, 1),
                         colored(vertexAt(32, 32, 0.7), 0, 0, 1), {});
        };
        if (nearFirst) {
            nearTri();
            farTri();
        } else {
            farTri();
            nearTri();
        }
        EXPECT_EQ(p.view.at(5, 5), 0xFF0000U);    // both cover it, the near one shows
        EXPECT_EQ(p.view.at(28, 20), 0x0000FFU);  // only the far one
        EXPECT_EQ(p.view.at(2, 27), 0xFF0000U);   // only the near one
    }
}

TEST(Rasterizer, GouraudInterpolatesVertexColours) {
    Picture p(64, 64);
    drawTriangle(p.view, p.depth, colored(vertexAt(0, 0), 1, 0, 0),
                 colored(vertexAt(63, 0), 0, 1, 0), colored(vertexAt(0, 63), 0, 0, 1), {});
    const Xrgb nearRed = p.view.at(0, 0);
    EXPECT_GE(red(nearRed), 245);
    // Pixel (20,20)'s centre (20.5, 20.5) has barycentrics (22/63, 20.5/63, 20.5/63).
    const Xrgb mid = p.view.at(20, 20);
    EXPECT_NEAR(red(mid), 255.0 * 22 / 63, 1.0);
    EXPECT_NEAR(green(mid), 255.0 * 20.5 / 63, 1.0);
    EXPECT_NEAR(blue(mid), 255.0 * 20.5 / 63, 1.0);
}

TEST(Rasterizer, PerspectiveCorrectTextureAndColour) {
    // A quad from x=0 (w=1) to x=64 (w=4): the attribute's screen midpoint is
    // not its 3D midpoint. u = 0.5 lies where 1/w interpolation puts it:
    // s = (0.5/4) / (0.5 + 0.5/4)... solved: s with (1-s)*0 + s*(1/4)*1 over
    // ((1-s) + s/4) = 0.5  =>  s = 0.8 of the way, x = 51.2.
    Picture p(64, 8);
    Texture tex;
    tex.width = 2;
    tex.height = 1;
    tex.texels = {0xFFFF0000U, 0xFF0000FFU};
    auto a = vertexAt(0, 0, 0.5, 1.0), b = vertexAt(64, 0, 0.5, 4.0), c = vertexAt(64, 8, 0.5, 4.0),
         d = vertexAt(0, 8, 0.5, 1.0);
    a.u = Q12::fromInt(0);
    d.u = Q12::fromInt(0);
    b.u = Q12::fromInt(1);
    c.u = Q12::fromInt(1);
    const TriangleState state{&tex, false};
    drawTriangle(p.view, p.depth, a, b, c, state);
    drawTriangle(p.view, p.depth, a, c, d, state);
    for (int x = 0; x < 64; ++x) {
        const bool firstTexel = x + 0.5 < 51.2;
        if (std::abs(x + 0.5 - 51.2) < 0.6) continue;
        EXPECT_EQ(p.view.at(x, 4), firstTexel ? 0xFF0000U : 0x0000FFU) << x;
    }
}

TEST(Rasterizer, AlphaBlendsOverWhatIsThere) {
    Picture p(16, 16);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) p.view.at(x, y) = 0x646464;  // grey 100
    }
    drawTriangle(p.view, p.depth, colored(vertexAt(0, 0), 1, 0, 0, 0.25),
                 colored(vertexAt(16, 0), 1, 0, 0, 0.25), colored(vertexAt(0, 16), 1, 0, 0, 0.25),
                 {nullptr, true});
    const Xrgb c = p.view.at(2, 2);
    EXPECT_NEAR(red(c), 0.25 * 255 + 0.75 * 100, 1);
    EXPECT_NEAR(green(c), 0.75 * 100, 1);
    EXPECT_EQ(p.view.at(14, 14), 0x646464U);
}

TEST(MeshRenderer, FarOffAndBehindCameraGeometryIsClippedSafely) {
    CameraModel camera;
    camera.width = 64;
    camera.height = 48;
    camera.fx = camera.fy = 50;
    camera.cx = 31.5;
    camera.cy = 23.5;
    std::vector<Xrgb> memory(80 * 60, 0xDEADBEEF);
    const FramebufferView view{memory.data() + 80 * 6 + 8, 64, 48, 80};
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) view.at(x, y) = 0;
    }
    MeshRenderer renderer(64, 48);
    renderer.beginFrame();
    Mesh mesh;
    // One huge triangle in the plane z = 1 + 0.01 y, facing the camera, one
    // corner behind it: clipped at the near plane and the guard band.
    for (const Vec3f& p : {Vec3f(-1000, 50, 1.5), Vec3f(1000, 50, 1.5), Vec3f(0, -500, -4)}) {
        Vertex v;
        v.position = p;
        v.normal = Vec3f(0, 0, -1);
        mesh.vertices.push_back(v);
    }
    mesh.indices = {0, 1, 2};
    DrawList list;
    list.items.push_back({&mesh, Mat4f::Identity(), {}});
    renderer.draw(view, list, projectionFor(camera, 64, 48));
    long drawn = 0;
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) drawn += view.at(x, y) != 0;
    }
    EXPECT_GT(drawn, 0);
    EXPECT_EQ(renderer.trianglesDrawn() > 0, true);
    long damaged = 0;
    for (int r = 0; r < 60; ++r) {
        for (int x = 0; x < 80; ++x) {
            const bool inside = r >= 6 && r < 54 && x >= 8 && x < 72;
            damaged += !inside && memory[static_cast<std::size_t>(r) * 80 + x] != 0xDEADBEEF;
        }
    }
    EXPECT_EQ(damaged, 0);
}

TEST(MeshRenderer, BackFacesOfACubeAreCulled) {
    CameraModel camera;
    camera.width = 64;
    camera.height = 64;
    camera.fx = camera.fy = 64;
    camera.cx = camera.cy = 31.5;
    const Mesh cube = unitCube();
    MemoryFramebuffer memory(64, 64);
    MeshRenderer renderer(64, 64);
    renderer.beginFrame();
    DrawList list;
    DrawItem item{&cube, Mat4f::Identity(), {}};
    item.modelView(2, 3) = 3.0F;  // 3 m in front, seen straight on: one face
    list.items.push_back(item);
    renderer.draw(memory.view(), list, projectionFor(camera, 64, 64));
    EXPECT_EQ(renderer.trianglesDrawn(), 2);
}

}  // namespace
}  // namespace marq::gfx::raster
