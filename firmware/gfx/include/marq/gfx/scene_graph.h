#pragma once
/// \file
/// The scene graph (after the thesis' StbSG, chapter 4.2.2): nodes own typed,
/// named fields that can be listed and set from text (reflection), fields of
/// compatible types are connected so data flows across the graph (a marker's
/// pose into a transform), and a traversal turns the graph into the DrawList
/// every compositor backend draws. Scenes are usually loaded from XML
/// (marq/gfx/scene_file.h, docs/scene.md); the concrete nodes are in
/// marq/gfx/scene_nodes.h.
///
/// Per frame: Scene::update() sets the marker nodes from the detections and
/// the animations from the frame time, then copies every connection whose
/// source changed; Scene::render() traverses. Neither allocates once the
/// draw list has grown to the scene's size.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/base/detection.h"
#include "marq/base/error.h"
#include "marq/gfx/draw_list.h"

namespace marq::gfx::scene {

class Node;

enum class FieldType { Bool, Int, Float, Vec3, Color, Rotation, Matrix, String, Enum, FloatList };

/// "bool", "int", ... as written in docs/scene.md.
std::string_view fieldTypeName(FieldType type);

using Quatf = Eigen::Quaternionf;

/// A named, typed attribute of a node. Every change bumps version(), which
/// connections and cached matrices compare against (StbSG's dirty flag).
class Field {
public:
    Field(const Field&) = delete;
    Field& operator=(const Field&) = delete;
    virtual ~Field() = default;

    const std::string& name() const { return name_; }
    FieldType type() const { return type_; }
    Node& owner() const { return owner_; }
    std::uint64_t version() const { return version_; }

    /// Parses `text` in the field's format (docs/scene.md); throws
    /// marq::Error saying what was expected. The field is unchanged then.
    virtual void set(std::string_view text) = 0;
    /// The value in the format set() reads.
    virtual std::string text() const = 0;
    /// What set() accepts, for error messages ("3 numbers x y z").
    virtual std::string expected() const = 0;

    /// Whether a connection from `source` into this field is possible: the
    /// same type, or bool into int (true = 0, false = -1: a marker's
    /// visibility choosing a Switch's child).
    bool accepts(const Field& source) const;
    /// Copies source's value (accepts(source) must hold). No allocation
    /// except for string fields.
    virtual void copyFrom(const Field& source) = 0;

protected:
    /// Registers the field with its owner (in declaration order).
    Field(Node& owner, std::string name, FieldType type);
    void touch() { ++version_; }

private:
    Node& owner_;
    std::string name_;
    FieldType type_;
    std::uint64_t version_ = 0;
};

/// Text formats: bool "true"/"false" (also 1/0); int and float one number;
/// vec3 "x y z"; color "r g b" or "r g b a" in [0,1]; rotation "x y z angle"
/// (axis, radians; VRML's SFRotation), kept as a unit quaternion; matrix 16
/// numbers row by row (acting on column vectors, translation in the last
/// column); string as is; float list any count of numbers. Numbers may be
/// separated by spaces or commas.
template <class T, FieldType kType>
class ValueField final : public Field {
public:
    ValueField(Node& owner, std::string name, T initial)
        : Field(owner, std::move(name), kType), value_(std::move(initial)) {}

    const T& get() const { return value_; }
    void setValue(const T& value);
    void set(std::string_view text) override;
    std::string text() const override;
    std::string expected() const override;
    void copyFrom(const Field& source) override;

private:
    T value_;
};

using BoolField = ValueField<bool, FieldType::Bool>;
using IntField = ValueField<int, FieldType::Int>;
using FloatField = ValueField<float, FieldType::Float>;
using Vec3Field = ValueField<Vec3f, FieldType::Vec3>;
using ColorField = ValueField<Vec4f, FieldType::Color>;
using RotationField = ValueField<Quatf, FieldType::Rotation>;
using MatrixField = ValueField<Mat4f, FieldType::Matrix>;
using StringField = ValueField<std::string, FieldType::String>;
using FloatListField = ValueField<std::vector<float>, FieldType::FloatList>;

/// One of a fixed list of names (StbSG's REGISTER_FIELD_TYPE_ENUM).
class EnumField final : public Field {
public:
    EnumField(Node& owner, std::string name, std::vector<std::string> names, int initial = 0);
    int get() const { return index_; }
    const std::string& selectedName() const { return names_[static_cast<std::size_t>(index_)]; }
    void setIndex(int index);
    void set(std::string_view text) override;
    std::string text() const override { return selectedName(); }
    std::string expected() const override;
    void copyFrom(const Field& source) override;

private:
    std::vector<std::string> names_;
    int index_;
};

/// What update() gets each frame.
struct FrameInput {
    std::span<const Detection> detections;
    double timeS = 0;  ///< frame time, seconds since the scene started
};

/// Where the picture goes: the calibration (for the video camera and for
/// placing text) and the output size.
struct SceneContext {
    std::optional<CameraModel> camera;
    int width = 0;
    int height = 0;
};

/// A Text node's placeholder for the 2D widget layer: where its anchor lands
/// on the picture. The string is borrowed from the node.
struct SceneText {
    std::string_view text;
    Vec2f pixel = Vec2f::Zero();  ///< image coordinates of the anchor
    float depthM = 0;             ///< eye-space z of the anchor
    float heightPx = 0;
    Argb color = 0xFFFFFFFFU;
};

/// State that travels down the graph while rendering. Separators save and
/// restore it (a copy on the C++ stack; nothing is allocated).
struct RenderState {
    Mat4f modelView = Mat4f::Identity();
    Material material;
    std::optional<Mat4f> projection;
    DrawList* list = nullptr;
    std::vector<SceneText>* texts = nullptr;
    const SceneContext* context = nullptr;
};

/// Loading context handed to Node::prepare(): relative file names in a
/// scene (glTF) are resolved against `directory`.
struct PrepareContext {
    std::filesystem::path directory;
    const SceneContext* context = nullptr;
};

class Node {
public:
    Node(const Node&) = delete;
    Node& operator=(const Node&) = delete;
    virtual ~Node() = default;

    /// The element name in scene files ("Transform").
    virtual std::string_view typeName() const = 0;

    /// The DEF name; empty when unnamed. Unique within a scene.
    const std::string& name() const { return name_; }
    void setName(std::string name) { name_ = std::move(name); }

    /// The fields in declaration order (reflection).
    std::span<Field* const> fields() const { return fields_; }
    /// nullptr when the node has no such field.
    Field* field(std::string_view name) const;

    /// Groups hold children (borrowed: the Scene owns every node, so a node
    /// may appear in several places, DEF/USE).
    virtual bool isGroup() const { return false; }
    std::span<Node* const> children() const { return children_; }
    /// Throws marq::Error for a non-group.
    void addChild(Node& child);

    /// Called once after loading, before the first frame: check field values
    /// that depend on each other and load external content (glTF files).
    /// Throws marq::Error with the reason (the loader adds file and line).
    virtual void prepare(const PrepareContext& context);
    /// Called each frame before connections are copied; only nodes that
    /// override wantsUpdate() are called.
    virtual bool wantsUpdate() const { return false; }
    virtual void update(const FrameInput& frame);
    /// Adds this node's effect to the traversal (the default renders the
    /// children, as a Group).
    virtual void render(RenderState& state) const;

protected:
    Node() = default;
    void renderChildren(RenderState& state) const;

private:
    friend class Field;
    std::string name_;
    std::vector<Field*> fields_;
    std::vector<Node*> children_;
};

/// Node types by element name, for loading. Built-in types are registered
/// before first use; an application adds its own with registerNodeType().
using NodeFactory = std::function<std::unique_ptr<Node>()>;
void registerNodeType(std::string typeName, NodeFactory factory);
/// nullptr for an unknown type.
std::unique_ptr<Node> createNode(std::string_view typeName);
/// Every registered type name, sorted.
std::vector<std::string> nodeTypeNames();

/// What Scene::prepare() throws: the node that failed (so a loader can name
/// its line) and the reason.
class NodeError : public Error {
public:
    NodeError(const Node& node, const std::string& reason);
    const Node& node() const { return *node_; }
    const std::string& reason() const { return reason_; }

private:
    const Node* node_;
    std::string reason_;
};

class Scene {
public:
    explicit Scene(SceneContext context = {});
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    const SceneContext& context() const { return context_; }

    /// The root group (element <Scene>).
    Node& root() { return *root_; }
    const Node& root() const { return *root_; }

    /// Takes ownership; the node may then be added as a child anywhere.
    Node& adopt(std::unique_ptr<Node> node);
    template <class T>
    T& make() {
        return static_cast<T&>(adopt(std::make_unique<T>()));
    }
    /// The node with this DEF name, or nullptr.
    Node* find(std::string_view name) const;
    std::span<const std::unique_ptr<Node>> nodes() const { return nodes_; }

    /// Every frame, after update, `to` takes `from`'s value when `from` has
    /// changed. Throws marq::Error for incompatible types.
    void connect(Field& from, Field& to);
    std::size_t connectionCount() const { return connections_.size(); }

    /// prepare() on every node, then a check that no group contains itself.
    /// The loader calls it; scenes built in code call it once themselves.
    /// Throws NodeError.
    void prepare(const PrepareContext& context);

    /// Markers, animations, then connections in the order they were made.
    void update(const FrameInput& frame);
    /// Replaces list.items (and list.light, list.projection) by the
    /// traversal's output; `texts`, when given, gets the Text nodes.
    void render(DrawList& list, std::vector<SceneText>* texts = nullptr) const;

private:
    static constexpr std::uint64_t kNeverCopied = ~std::uint64_t{0};
    struct Connection {
        Field* from;
        Field* to;
        std::uint64_t copiedVersion;
    };

    SceneContext context_;
    std::vector<std::unique_ptr<Node>> nodes_;
    Node* root_ = nullptr;
    std::vector<Node*> updated_;
    std::vector<Connection> connections_;
    mutable std::size_t itemsSeen_ = 0;
};

}  // namespace marq::gfx::scene
