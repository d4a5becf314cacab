// Field types of the scene graph: parsing from and printing to the text of
// scene files, and copying along connections.
#include <array>
#include <cmath>
#include <sstream>

#include "marq/base/error.h"
#include "marq/gfx/scene_graph.h"
#include "xml/scalar.h"

namespace marq::gfx::scene {
namespace {

bool isSeparator(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ','; }

/// Every number in `text`; nullopt when something is not a number.
std::optional<std::vector<float>> parseNumbers(std::string_view text) {
    std::vector<float> numbers;
    std::size_t i = 0;
    while (i < text.size()) {
        if (isSeparator(text[i])) {
            ++i;
            continue;
        }
        std::size_t end = i;
        while (end < text.size() && !isSeparator(text[end])) ++end;
        std::string_view word = text.substr(i, end - i);
        if (word.front() == '+') word.remove_prefix(1);  // from_chars does not take a leading '+'
        const std::optional<float> value = xml::parseScalar<float>(word);
        if (!value || !std::isfinite(*value)) return std::nullopt;
        numbers.push_back(*value);
        i = end;
    }
    return numbers;
}

std::vector<float> numbersOrThrow(std::string_view text, std::size_t count,
                                  const std::string& expected) {
    auto numbers = parseNumbers(text);
    if (!numbers || numbers->size() != count) {
        throw Error("expected " + expected + ", got \"" + std::string(text) + "\"");
    }
    return *numbers;
}

std::string joined(std::span<const float> values) {
    std::ostringstream out;
    for (std::size_t i = 0; i < values.size(); ++i) out << (i == 0 ? "" : " ") << values[i];
    return out.str();
}

}  // namespace

std::string_view fieldTypeName(FieldType type) {
    switch (type) {
        case FieldType::Bool: return "bool";
        case FieldType::Int: return "int";
        case FieldType::Float: return "float";
        case FieldType::Vec3: return "vec3";
        case FieldType::Color: return "color";
        case FieldType::Rotation: return "rotation";
        case FieldType::Matrix: return "matrix";
        case FieldType::String: return "string";
        case FieldType::Enum: return "enum";
        case FieldType::FloatList: return "float list";
    }
    return "?";
}

Field::Field(Node& owner, std::string name, FieldType type)
    : owner_(owner), name_(std::move(name)), type_(type) {
    owner.fields_.push_back(this);
}

bool Field::accepts(const Field& source) const {
    if (source.type() == type()) return type() != FieldType::Enum;
    return source.type() == FieldType::Bool && type() == FieldType::Int;
}

template <class T, FieldType kType>
void ValueField<T, kType>::setValue(const T& value) {
    value_ = value;
    touch();
}

template <class T, FieldType kType>
void ValueField<T, kType>::copyFrom(const Field& source) {
    if constexpr (kType == FieldType::Int) {
        if (source.type() == FieldType::Bool) {
            // A visibility flag choosing a Switch's first child or none.
            setValue(static_cast<const BoolField&>(source).get() ? 0 : -1);
            return;
        }
    }
    const auto& typed = static_cast<const ValueField&>(source);
    if constexpr (kType == FieldType::String || kType == FieldType::FloatList) {
        if (typed.get() == value_) return;
    }
    setValue(typed.get());
}

template <class T, FieldType kType>
std::string ValueField<T, kType>::expected() const {
    if constexpr (kType == FieldType::Bool) return "true or false";
    if constexpr (kType == FieldType::Int) return "an integer";
    if constexpr (kType == FieldType::Float) return "a number";
    if constexpr (kType == FieldType::Vec3) return "3 numbers (x y z)";
    if constexpr (kType == FieldType::Color) return "3 or 4 numbers in [0,1] (r g b [a])";
    if constexpr (kType == FieldType::Rotation) return "4 numbers (axis x y z, angle in radians)";
    if constexpr (kType == FieldType::Matrix) return "16 numbers (a 4x4 matrix row by row)";
    if constexpr (kType == FieldType::String) return "text";
    if constexpr (kType == FieldType::FloatList) return "numbers";
    return "?";
}

template <class T, FieldType kType>
void ValueField<T, kType>::set(std::string_view text) {
    const std::string what = expected();
    if constexpr (kType == FieldType::Bool) {
        if (text == "true" || text == "1") {
            setValue(true);
        } else if (text == "false" || text == "0") {
            setValue(false);
        } else {
            throw Error("expected " + what + ", got \"" + std::string(text) + "\"");
        }
    } else if constexpr (kType == FieldType::Int) {
        const std::optional<int> value = xml::parseScalar<int>(text);
        if (!value) throw Error("expected " + what + ", got \"" + std::string(text) + "\"");
        setValue(*value);
    } else if constexpr (kType == FieldType::Float) {
        setValue(numbersOrThrow(text, 1, what)[0]);
    } else if constexpr (kType == FieldType::Vec3) {
        const auto n = numbersOrThrow(text, 3, what);
        setValue(Vec3f(n[0], n[1], n[2]));
    } else if constexpr (kType == FieldType::Color) {
        auto n = parseNumbers(text);
        if (!n || (n->size() != 3 && n->size() != 4)) {
            throw Error("expected " + what + ", got \"" + std::string(text) + "\"");
        }
        if (n->size() == 3) n->push_back(1.0F);
        for (const float c : *n) {
            if (c < 0.0F || c > 1.0F) {
                throw Error("expected " + what + ", got \"" + std::string(text) +
                            "\" (a component outside [0,1])");
            }
        }
        setValue(Vec4f((*n)[0], (*n)[1], (*n)[2], (*n)[3]));
    } else if constexpr (kType == FieldType::Rotation) {
        const auto n = numbersOrThrow(text, 4, what);
        const Vec3f axis(n[0], n[1], n[2]);
        if (axis.norm() < 1e-6F) {
            if (n[3] != 0.0F) {
                throw Error("expected " + what + ", got \"" + std::string(text) +
                            "\" (the axis is zero)");
            }
            setValue(Quatf::Identity());
        } else {
            setValue(Quatf(Eigen::AngleAxisf(n[3], axis.normalized())));
        }
    } else if constexpr (kType == FieldType::Matrix) {
        const auto n = numbersOrThrow(text, 16, what);
        Mat4f m;
        std::size_t i = 0;
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) m(r, c) = n[i++];
        }
        setValue(m);
    } else if constexpr (kType == FieldType::String) {
        setValue(std::string(text));
    } else if constexpr (kType == FieldType::FloatList) {
        auto n = parseNumbers(text);
        if (!n) throw Error("expected " + what + ", got \"" + std::string(text) + "\"");
        setValue(*n);
    }
}

template <class T, FieldType kType>
std::string ValueField<T, kType>::text() const {
    if constexpr (kType == FieldType::Bool) {
        return value_ ? "true" : "false";
    } else if constexpr (kType == FieldType::Int) {
        return std::to_string(value_);
    } else if constexpr (kType == FieldType::Float) {
        return joined(std::span<const float>(&value_, 1));
    } else if constexpr (kType == FieldType::Vec3 || kType == FieldType::Color) {
        return joined(std::span<const float>(value_.data(), value_.size()));
    } else if constexpr (kType == FieldType::Rotation) {
        const Eigen::AngleAxisf aa(value_);
        const std::array<float, 4> n{aa.axis().x(), aa.axis().y(), aa.axis().z(), aa.angle()};
        return joined(n);
    } else if constexpr (kType == FieldType::Matrix) {
        std::array<float, 16> n{};
        std::size_t i = 0;
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) n[i++] = value_(r, c);
        }
        return joined(n);
    } else if constexpr (kType == FieldType::String) {
        return value_;
    } else {
        return joined(value_);
    }
}

template class ValueField<bool, FieldType::Bool>;
template class ValueField<int, FieldType::Int>;
template class ValueField<float, FieldType::Float>;
template class ValueField<Vec3f, FieldType::Vec3>;
template class ValueField<Vec4f, FieldType::Color>;
template class ValueField<Quatf, FieldType::Rotation>;
template class ValueField<Mat4f, FieldType::Matrix>;
template class ValueField<std::string, FieldType::String>;
template class ValueField<std::vector<float>, FieldType::FloatList>;

EnumField::EnumField(Node& owner, std::string name, std::vector<std::string> names, int initial)
    : Field(owner, std::move(name), FieldType::Enum), names_(std::move(names)), index_(initial) {}

void EnumField::setIndex(int index) {
    if (index < 0 || static_cast<std::size_t>(index) >= names_.size()) {
        throw Error("enum index " + std::to_string(index) + " out of range (" + expected() + ")");
    }
    index_ = index;
    touch();
}

void EnumField::set(std::string_view text) {
    for (std::size_t i = 0; i < names_.size(); ++i) {
        if (names_[i] == text) {
            setIndex(static_cast<int>(i));
            return;
        }
    }
    throw Error("expected " + expected() + ", got \"" + std::string(text) + "\"");
}

std::string EnumField::expected() const {
    std::string list = "one of ";
    for (std::size_t i = 0; i < names_.size(); ++i) list += (i == 0 ? "" : ", ") + names_[i];
    return list;
}

void EnumField::copyFrom(const Field& source) {
    throw Error("enum field " + name() + " cannot be the target of connection from " +
                source.name());
}

}  // namespace marq::gfx::scene
