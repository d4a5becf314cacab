#include "widgets/widgets.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

namespace marq::gfx::ui {
namespace {

// Ring bubbles at the back are this fraction of the front one's radius.
constexpr float kBackScale = 0.55F;
constexpr int kProfilerPadding = 3;

/// Copies as much of `text` as fits, cutting at a code point boundary.
std::size_t copyText(std::string_view text, std::span<char> out) {
    std::size_t length = std::min(text.size(), out.size());
    while (length > 0 && length < text.size() &&
           (static_cast<unsigned char>(text[length]) & 0xC0) == 0x80) {
        --length;
    }
    std::copy_n(text.data(), length, out.data());
    return length;
}

}  // namespace

void Panel::draw(Layer& layer) {
    layer.fillRect(rect, color);
    if (borderWidth > 0) layer.strokeRect(rect, borderWidth, border);
}

Label::Label(FontFace& face, int x, int y, int width, Align align, Argb32 color)
    : face_(face), x_(x), y_(y), width_(width), align_(align), color_(color) {
    text_.reserve(kTextCapacity);
    lines_.reserve(16);
}

void Label::setText(std::string_view text) {
    if (text == text_) return;
    text_.assign(text);
    lines_.clear();
    const std::string_view all = text_;
    const auto limit = [&](std::size_t found, std::size_t end) {
        return found == std::string_view::npos || found > end ? end : found;
    };
    std::size_t start = 0;
    while (start <= all.size()) {
        const std::size_t end = limit(all.find('\n', start), all.size());
        std::size_t lineStart = start;
        while (width_ > 0) {
            // The longest run of whole words from lineStart that fits.
            std::size_t fitEnd = std::string_view::npos;
            std::size_t pos = lineStart;
            std::size_t next = end;
            while (true) {
                next = limit(all.find(' ', pos), end);
                if (face_.advanceWidth(all.substr(lineStart, next - lineStart)) > width_) break;
                fitEnd = next;
                if (next == end) break;
                pos = next + 1;
            }
            // A word wider than the line gets a line of its own.
            if (fitEnd == std::string_view::npos) fitEnd = limit(all.find(' ', lineStart), end);
            if (fitEnd >= end) break;
            lines_.emplace_back(lineStart, fitEnd - lineStart);
            lineStart = fitEnd + 1;
        }
        lines_.emplace_back(lineStart, end - lineStart);
        start = end + 1;
    }
    dirty = true;
}

int Label::lineX(std::string_view line) {
    if (width_ <= 0 || align_ == Align::Left) return x_;
    const int advance = face_.advanceWidth(line);
    return align_ == Align::Center ? x_ + (width_ - advance) / 2 : x_ + width_ - advance;
}

Rect Label::bounds() {
    Rect box{x_, y_, std::max(width_, 0), static_cast<int>(lines_.size()) * face_.lineHeight()};
    int baseline = y_ + face_.ascender();
    const std::string_view all = text_;
    for (const auto& [offset, length] : lines_) {
        const std::string_view line = all.substr(offset, length);
        box = box.united(face_.measureInk(lineX(line), baseline, line));
        baseline += face_.lineHeight();
    }
    return box;
}

void Label::draw(Layer& layer) {
    int baseline = y_ + face_.ascender();
    const std::string_view all = text_;
    for (const auto& [offset, length] : lines_) {
        const std::string_view line = all.substr(offset, length);
        face_.draw(layer, lineX(line), baseline, line, color_);
        baseline += face_.lineHeight();
    }
}

Button::Button(FontFace& face, Rect rect) : face_(face), rect_(rect) {
    text_.reserve(kTextCapacity);
}

void Button::setText(std::string_view text) {
    if (text == text_) return;
    text_.assign(text);
    dirty = true;
}

void Button::setFocused(bool focused) {
    if (focused == focused_) return;
    focused_ = focused;
    dirty = true;
}

bool Button::addAction(ButtonAction action) {
    if (actionCount_ == kMaxActions) return false;
    actions_[actionCount_++] = action;
    return true;
}

void Button::draw(Layer& layer) {
    layer.fillRect(rect_, background);
    layer.strokeRect(rect_, focused_ ? 2 : 1, focused_ ? focusColor : border);
    const int x = rect_.x + (rect_.w - face_.advanceWidth(text_)) / 2;
    const int textHeight = face_.ascender() + face_.descender();
    const int baseline = rect_.y + (rect_.h - textHeight) / 2 + face_.ascender();
    // Text never leaves the button.
    const Rect clip = layer.clip();
    layer.setClip(clip.intersected(rect_));
    face_.draw(layer, x, baseline, text_, color);
    layer.setClip(clip);
}

void ProgressBar::setValue(double fraction) {
    const double clamped = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
    if (clamped == value_) return;
    const int before = fillWidth();
    value_ = clamped;
    if (fillWidth() != before) dirty = true;
}

int ProgressBar::fillWidth() const {
    const int inner = std::max(rect_.w - 2 * kBorder, 0);
    return static_cast<int>(std::lround(value_ * inner));
}

void ProgressBar::draw(Layer& layer) {
    const Rect inner{rect_.x + kBorder, rect_.y + kBorder, rect_.w - 2 * kBorder,
                     rect_.h - 2 * kBorder};
    const int filled = fillWidth();
    layer.fillRect({inner.x, inner.y, filled, inner.h}, fill);
    layer.fillRect({inner.x + filled, inner.y, inner.w - filled, inner.h}, background);
    layer.strokeRect(rect_, kBorder, border);
}

void ImageWidget::draw(Layer& layer) {
    layer.blendPremultiplied(x_, y_, image_->pixels.data(), image_->width, image_->height,
                             image_->width);
}

void MarkerFrame::update(std::span<const Detection> detections) {
    bool seen = false;
    for (const Detection& d : detections) {
        if (markers.empty() || std::find(markers.begin(), markers.end(), d.id) != markers.end()) {
            seen = true;
            break;
        }
    }
    if (seen != seen_) {
        seen_ = seen;
        dirty = true;
    }
}

void MarkerFrame::draw(Layer& layer) {
    if (seen_) layer.strokeRect(area_, thickness, color);
}

Ring::Ring(FontFace& face, float cx, float cy, float rx, float ry, float radius,
           std::vector<Item> items, int slots)
    : face_(face),
      cx_(cx),
      cy_(cy),
      rx_(rx),
      ry_(ry),
      radius_(radius),
      items_(std::move(items)),
      slots_(std::clamp(std::max(slots, static_cast<int>(items_.size())), 1,
                        static_cast<int>(kMaxSlots))) {
    for (const Item& item : items_) {
        textHalfWidth_ = std::max(textHalfWidth_, face_.advanceWidth(item.text) / 2 + 2);
        if (item.image) textHalfWidth_ = std::max(textHalfWidth_, item.image->width / 2 + 1);
    }
}

void Ring::rotate(int steps) {
    const int next = ((selection_ + steps) % slots_ + slots_) % slots_;
    if (next == selection_) return;
    selection_ = next;
    dirty = true;
}

std::string_view Ring::selectedText() const {
    const auto index = static_cast<std::size_t>(selection_);
    return index < items_.size() ? std::string_view(items_[index].text) : std::string_view();
}

const Ring::Item* Ring::item(int index) const {
    return index >= 0 && static_cast<std::size_t>(index) < items_.size()
               ? &items_[static_cast<std::size_t>(index)]
               : nullptr;
}

int Ring::slotAt(float x, float y) const {
    // Front bubbles cover back ones, so the one nearest the front wins.
    int best = -1;
    float bestY = 0;
    for (int slot = 0; slot < slots_; ++slot) {
        const Placement p = placement(slot);
        const float dx = x - p.x;
        const float dy = y - p.y;
        if (dx * dx + dy * dy > p.radius * p.radius) continue;
        if (best < 0 || p.y > bestY) {
            best = slot;
            bestY = p.y;
        }
    }
    return best;
}

void Ring::setFocused(bool focused) {
    if (focused == focused_) return;
    focused_ = focused;
    dirty = true;
}

Ring::Placement Ring::placement(int slot) const {
    const double angle = std::numbers::pi / 2 + 2 * std::numbers::pi * (slot - selection_) / slots_;
    // y grows downwards: sin = 1 is the bottom of the ellipse, the front.
    const auto depth = static_cast<float>((1 + std::sin(angle)) / 2);
    return {cx_ + rx_ * static_cast<float>(std::cos(angle)),
            cy_ + ry_ * static_cast<float>(std::sin(angle)),
            radius_ * (kBackScale + (1 - kBackScale) * depth), slot == selection_};
}

Rect Ring::bounds() {
    const int halfW = static_cast<int>(
        std::ceil(rx_ + std::max(radius_ + 3, static_cast<float>(textHalfWidth_))));
    const int halfH = static_cast<int>(std::ceil(ry_ + radius_ + 3));
    const int x = static_cast<int>(std::floor(cx_));
    const int y = static_cast<int>(std::floor(cy_));
    return {x - halfW, y - halfH, 2 * halfW + 2, 2 * halfH + 2};
}

void Ring::draw(Layer& layer) {
    // Back to front: a fixed array, sorted by depth, no allocation.
    std::array<int, kMaxSlots> order{};
    for (int i = 0; i < slots_; ++i) order[static_cast<std::size_t>(i)] = i;
    std::sort(order.begin(), order.begin() + slots_,
              [&](int a, int b) { return placement(a).y < placement(b).y; });
    for (int i = 0; i < slots_; ++i) {
        const int slot = order[static_cast<std::size_t>(i)];
        const Placement p = placement(slot);
        if (p.front) {
            layer.fillDisc(p.x, p.y, p.radius + (focused_ ? 3 : 2),
                           focused_ ? focusColor : highlight);
        }
        layer.fillDisc(p.x, p.y, p.radius, bubble);
        const auto index = static_cast<std::size_t>(slot);
        if (index >= items_.size()) continue;
        const Item& item = items_[index];
        if (item.image) {
            layer.blendPremultiplied(static_cast<int>(std::lround(p.x)) - item.image->width / 2,
                                     static_cast<int>(std::lround(p.y)) - item.image->height / 2,
                                     item.image->pixels.data(), item.image->width,
                                     item.image->height, item.image->width);
        } else {
            const int x = static_cast<int>(std::lround(p.x)) - face_.advanceWidth(item.text) / 2;
            const int baseline =
                static_cast<int>(std::lround(p.y)) + (face_.ascender() - face_.descender()) / 2;
            face_.draw(layer, x, baseline, item.text, textColor);
        }
    }
}

Profiler::Profiler(FontFace& face, int x, int y, double refreshS)
    : face_(face),
      x_(x),
      y_(y),
      width_(face.advanceWidth("tracking 0000.00 ms") + 2 * kProfilerPadding),
      refreshNs_(static_cast<std::int64_t>(std::max(refreshS, 0.0) * 1e9)) {}

void Profiler::add(std::int64_t nowNs, std::span<const StageTime> stages) {
    if (windowStartNs_ < 0) windowStartNs_ = nowNs;
    ++frames_;
    for (const StageTime& stage : stages) {
        std::size_t i = 0;
        while (i < stageCount_ && names_[i] != stage.name) ++i;
        if (i == stageCount_) {
            if (stageCount_ == kMaxStages) continue;
            names_[stageCount_++] = stage.name;
        }
        sumNs_[i] += stage.ns;
        ++counts_[i];
    }
    if (nowNs - windowStartNs_ >= refreshNs_ && frames_ > 1) refresh(nowNs);
}

void Profiler::refresh(std::int64_t nowNs) {
    const auto format = [](std::array<char, kLineBytes>& line, std::string_view name, double value,
                           std::string_view unit) {
        char* out = line.data();
        char* const end = line.data() + line.size() - 1;
        out += copyText(name, {out, static_cast<std::size_t>(end - out)});
        if (out < end) *out++ = ' ';
        const auto result = std::to_chars(out, end, value, std::chars_format::fixed, 2);
        out = result.ec == std::errc() ? result.ptr : out;
        out += copyText(unit, {out, static_cast<std::size_t>(end - out)});
        *out = '\0';
    };
    // Frames started in the window: frames_ - 1 intervals.
    const double windowS = static_cast<double>(nowNs - windowStartNs_) * 1e-9;
    format(lines_[0], "fps", windowS > 0 ? static_cast<double>(frames_ - 1) / windowS : 0.0, "");
    lineCount_ = 1;
    for (std::size_t i = 0; i < stageCount_; ++i) {
        const double meanMs =
            counts_[i] > 0 ? static_cast<double>(sumNs_[i]) * 1e-6 / static_cast<double>(counts_[i])
                           : 0.0;
        format(lines_[lineCount_++], names_[i], meanMs, " ms");
        sumNs_[i] = 0;
        counts_[i] = 0;
    }
    windowStartNs_ = nowNs;
    frames_ = 1;
    dirty = true;
}

Rect Profiler::bounds() {
    if (lineCount_ == 0) return {};
    return {x_, y_, width_,
            static_cast<int>(lineCount_) * face_.lineHeight() + 2 * kProfilerPadding};
}

void Profiler::draw(Layer& layer) {
    if (lineCount_ == 0) return;
    layer.fillRect(bounds(), background);
    int baseline = y_ + kProfilerPadding + face_.ascender();
    for (std::size_t i = 0; i < lineCount_; ++i) {
        face_.draw(layer, x_ + kProfilerPadding, baseline, lines_[i].data(), color);
        baseline += face_.lineHeight();
    }
}

void SceneTexts::set(std::span<const scene::SceneText> texts) {
    const std::size_t count = std::min(texts.size(), kMaxTexts);
    bool same = count == count_;
    std::array<Entry, kMaxTexts> next{};
    for (std::size_t i = 0; i < count; ++i) {
        const scene::SceneText& t = texts[i];
        Entry& e = next[i];
        const float height = std::clamp(t.heightPx, 4.0F, 256.0F);
        e.face = &fonts_.at(static_cast<int>(std::lround(height)));
        e.color = t.color;
        e.length = copyText(t.text, e.text);
        const bool finite = std::isfinite(t.pixel.x()) && std::isfinite(t.pixel.y()) &&
                            std::abs(t.pixel.x()) < 1e6F && std::abs(t.pixel.y()) < 1e6F;
        e.x = finite
                  ? static_cast<int>(std::lround(t.pixel.x())) - e.face->advanceWidth(e.view()) / 2
                  : -1000000;
        e.baseline = finite ? static_cast<int>(std::lround(t.pixel.y())) : -1000000;
        const Entry& old = entries_[i];
        same = same && old.x == e.x && old.baseline == e.baseline && old.face == e.face &&
               old.color == e.color && old.view() == e.view();
    }
    if (same) return;
    entries_ = next;
    count_ = count;
    dirty = true;
}

Rect SceneTexts::bounds() {
    Rect box;
    for (std::size_t i = 0; i < count_; ++i) {
        Entry& e = entries_[i];
        box = box.united(e.face->measureInk(e.x, e.baseline, e.view()));
    }
    return box;
}

void SceneTexts::draw(Layer& layer) {
    for (std::size_t i = 0; i < count_; ++i) {
        Entry& e = entries_[i];
        e.face->draw(layer, e.x, e.baseline, e.view(), e.color);
    }
}

}  // namespace marq::gfx::ui
