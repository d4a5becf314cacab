#include "marq/gfx/primitives.h"

#include <array>
#include <cmath>
#include <numbers>

namespace marq::gfx {

Mesh unitCube() {
    Mesh mesh;
    // Each face: outward normal and two in-plane axes (u right, v down as
    // seen from outside) so that corners listed u-, v- first wind CCW.
    struct Face {
        Vec3f normal, right, down;
    };
    const std::array<Face, 6> faces = {{{Vec3f(0, 0, 1), Vec3f(1, 0, 0), Vec3f(0, -1, 0)},
                                        {Vec3f(0, 0, -1), Vec3f(-1, 0, 0), Vec3f(0, -1, 0)},
                                        {Vec3f(1, 0, 0), Vec3f(0, 0, -1), Vec3f(0, -1, 0)},
                                        {Vec3f(-1, 0, 0), Vec3f(0, 0, 1), Vec3f(0, -1, 0)},
                                        {Vec3f(0, 1, 0), Vec3f(1, 0, 0), Vec3f(0, 0, 1)},
                                        {Vec3f(0, -1, 0), Vec3f(1, 0, 0), Vec3f(0, 0, -1)}}};
    for (const Face& face : faces) {
        const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
        const std::array<Vec2f, 4> uv = {Vec2f(0, 0), Vec2f(0, 1), Vec2f(1, 1), Vec2f(1, 0)};
        for (const Vec2f& t : uv) {
            Vertex v;
            v.position =
                0.5F * face.normal + (t.x() - 0.5F) * face.right + (t.y() - 0.5F) * face.down;
            v.normal = face.normal;
            v.uv = t;
            mesh.vertices.push_back(v);
        }
        for (const std::uint32_t i : {0U, 1U, 2U, 0U, 2U, 3U}) mesh.indices.push_back(base + i);
    }
    return mesh;
}

Texture checkerTexture(int size) {
    Texture texture;
    texture.width = size;
    texture.height = size;
    texture.texels.resize(static_cast<std::size_t>(size) * size);
    const int cell = std::max(1, size / 8);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const bool light = ((x / cell) + (y / cell)) % 2 == 0;
            texture.texels[static_cast<std::size_t>(y) * size + x] =
                light ? 0xFFFFFFFFU : 0xFFA0A0A0U;
        }
    }
    return texture;
}

Mesh uvSphere(int slices, int stacks) {
    Mesh mesh;
    slices = std::max(slices, 3);
    stacks = std::max(stacks, 2);
    for (int j = 0; j <= stacks; ++j) {
        const float v = static_cast<float>(j) / static_cast<float>(stacks);
        const float polar = v * std::numbers::pi_v<float>;
        for (int i = 0; i <= slices; ++i) {
            const float u = static_cast<float>(i) / static_cast<float>(slices);
            const float azimuth = u * 2.0F * std::numbers::pi_v<float>;
            Vertex vertex;
            vertex.normal = Vec3f(std::sin(polar) * std::cos(azimuth), std::cos(polar),
                                  -std::sin(polar) * std::sin(azimuth));
            vertex.position = vertex.normal;
            vertex.uv = Vec2f(u, v);
            mesh.vertices.push_back(vertex);
        }
    }
    const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (slices + 1) + i); };
    for (int j = 0; j < stacks; ++j) {
        for (int i = 0; i < slices; ++i) {
            // Counter-clockwise seen from outside; the pole rows keep one
            // triangle per quad (the other one is degenerate).
            if (j != 0)
                mesh.indices.insert(mesh.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j)});
            if (j != stacks - 1) {
                mesh.indices.insert(mesh.indices.end(),
                                    {at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
            }
        }
    }
    return mesh;
}

}  // namespace marq::gfx
