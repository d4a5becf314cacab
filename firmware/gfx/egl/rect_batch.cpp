#include "egl/rect_batch.h"

#include <GLES2/gl2.h>

#include <algorithm>
#include <cstdint>

namespace marq::gfx::egl {
namespace {

constexpr int kFloatsPerRectVertex = 5;  // x, y, r, g, b
constexpr int kVerticesPerRect = 6;

}  // namespace

RectBatch::RectBatch(int width, int height, const GlProgram& program)
    : width_(width), height_(height), program_(program) {
    floats_.reserve(kRectBatch * kVerticesPerRect * kFloatsPerRectVertex);
}

void RectBatch::draw(const RectList& rects) {
    for (const SolidRect& rect : rects.rects()) add(rect);
    flush();
}

// The list is clipped to its own size; this clips again to the picture's.
void RectBatch::add(const SolidRect& rect) {
    const int x0 = std::max(rect.x, 0);
    const int y0 = std::max(rect.y, 0);
    const int x1 = static_cast<int>(std::min<std::int64_t>(std::int64_t{rect.x} + rect.w, width_));
    const int y1 = static_cast<int>(std::min<std::int64_t>(std::int64_t{rect.y} + rect.h, height_));
    if (x0 >= x1 || y0 >= y1) return;
    if (floats_.size() + kVerticesPerRect * kFloatsPerRectVertex > floats_.capacity()) flush();
    const float r = static_cast<float>((rect.color >> 16) & 0xFF) / 255.0F;
    const float g = static_cast<float>((rect.color >> 8) & 0xFF) / 255.0F;
    const float b = static_cast<float>(rect.color & 0xFF) / 255.0F;
    const auto corner = [&](int cx, int cy) {
        floats_.insert(floats_.end(), {static_cast<float>(cx), static_cast<float>(cy), r, g, b});
    };
    corner(x0, y0);
    corner(x1, y0);
    corner(x1, y1);
    corner(x0, y0);
    corner(x1, y1);
    corner(x0, y1);
}

void RectBatch::flush() {
    if (floats_.empty()) return;
    glUseProgram(program_.id());
    glUniform2f(program_.uniform("pixelToNdc"), 2.0F / static_cast<float>(width_),
                2.0F / static_cast<float>(height_));
    const auto position = static_cast<GLuint>(program_.attribute("position"));
    const auto rgb = static_cast<GLuint>(program_.attribute("rgb"));
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    constexpr GLsizei kStride = kFloatsPerRectVertex * sizeof(float);
    glEnableVertexAttribArray(position);
    glEnableVertexAttribArray(rgb);
    glVertexAttribPointer(position, 2, GL_FLOAT, GL_FALSE, kStride, floats_.data());
    glVertexAttribPointer(rgb, 3, GL_FLOAT, GL_FALSE, kStride, floats_.data() + 2);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(floats_.size() / kFloatsPerRectVertex));
    glDisableVertexAttribArray(position);
    glDisableVertexAttribArray(rgb);
    floats_.clear();
}

}  // namespace marq::gfx::egl
