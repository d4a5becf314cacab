// Nodes, the node type registry and the per-frame work of a Scene.
#include "marq/gfx/scene_graph.h"

#include <algorithm>
#include <map>
#include <mutex>

#include "marq/base/error.h"
#include "marq/gfx/scene_nodes.h"

namespace marq::gfx::scene {
namespace {

struct Registry {
    std::mutex mutex;
    std::map<std::string, NodeFactory, std::less<>> factories;
};

template <class T>
void add(Registry& registry, const char* name) {
    registry.factories.emplace(name, [] { return std::make_unique<T>(); });
}

Registry& registry() {
    static Registry* instance = [] {
        auto* r = new Registry;  // never destroyed: factories may run during exit
        add<Group>(*r, "Group");
        add<Separator>(*r, "Separator");
        add<Switch>(*r, "Switch");
        add<Transform>(*r, "Transform");
        add<MatrixTransform>(*r, "MatrixTransform");
        add<MaterialNode>(*r, "Material");
        add<DirectionalLightNode>(*r, "DirectionalLight");
        add<CameraNode>(*r, "Camera");
        add<CubeNode>(*r, "Cube");
        add<SphereNode>(*r, "Sphere");
        add<Billboard>(*r, "Billboard");
        add<TextNode>(*r, "Text");
        add<MarkerNode>(*r, "Marker");
        add<PoseAnimator>(*r, "PoseAnimator");
        add<MorphAnimator>(*r, "MorphAnimator");
        add<GltfNode>(*r, "Gltf");
        return r;
    }();
    return *instance;
}

/// Depth-first walk that fails on a group reached again while inside it.
void checkAcyclic(const Node& node, std::vector<const Node*>& path) {
    if (std::find(path.begin(), path.end(), &node) != path.end()) {
        throw NodeError(node, "<" + std::string(node.typeName()) + "> \"" + node.name() +
                                  "\" contains itself (a USE inside its own DEF)");
    }
    path.push_back(&node);
    for (const Node* child : node.children()) checkAcyclic(*child, path);
    path.pop_back();
}

}  // namespace

Field* Node::field(std::string_view name) const {
    for (Field* f : fields_) {
        if (f->name() == name) return f;
    }
    return nullptr;
}

void Node::addChild(Node& child) {
    if (!isGroup()) {
        throw Error("<" + std::string(typeName()) + "> is not a group and cannot have children");
    }
    children_.push_back(&child);
}

void Node::prepare(const PrepareContext& /*context*/) {}

void Node::update(const FrameInput& /*frame*/) {}

void Node::render(RenderState& state) const { renderChildren(state); }

void Node::renderChildren(RenderState& state) const {
    for (const Node* child : children_) child->render(state);
}

void registerNodeType(std::string typeName, NodeFactory factory) {
    Registry& r = registry();
    const std::lock_guard lock(r.mutex);
    r.factories[std::move(typeName)] = std::move(factory);
}

std::unique_ptr<Node> createNode(std::string_view typeName) {
    Registry& r = registry();
    const std::lock_guard lock(r.mutex);
    const auto found = r.factories.find(typeName);
    if (found == r.factories.end()) return nullptr;
    return found->second();
}

std::vector<std::string> nodeTypeNames() {
    Registry& r = registry();
    const std::lock_guard lock(r.mutex);
    std::vector<std::string> names;
    for (const auto& [name, factory] : r.factories) names.push_back(name);
    return names;
}

Scene::Scene(SceneContext context) : context_(context) {
    root_ = &adopt(std::make_unique<Group>());
}

Node& Scene::adopt(std::unique_ptr<Node> node) {
    nodes_.push_back(std::move(node));
    return *nodes_.back();
}

Node* Scene::find(std::string_view name) const {
    if (name.empty()) return nullptr;
    for (const auto& node : nodes_) {
        if (node->name() == name) return node.get();
    }
    return nullptr;
}

void Scene::connect(Field& from, Field& to) {
    if (&from == &to) throw Error("a field cannot be connected to itself (" + from.name() + ")");
    if (!to.accepts(from)) {
        throw Error("cannot connect " + std::string(fieldTypeName(from.type())) + " field " +
                    from.name() + " to " + std::string(fieldTypeName(to.type())) + " field " +
                    to.name());
    }
    // The first update copies whatever the source holds, as if the value had
    // always flowed.
    connections_.push_back({&from, &to, kNeverCopied});
}

NodeError::NodeError(const Node& node, const std::string& reason)
    : Error(reason), node_(&node), reason_(reason) {}

void Scene::prepare(const PrepareContext& context) {
    updated_.clear();
    for (const auto& node : nodes_) {
        try {
            node->prepare(context);
        } catch (const NodeError&) {
            throw;
        } catch (const Error& e) {
            throw NodeError(*node, "<" + std::string(node->typeName()) + ">: " + e.what());
        }
        if (node->wantsUpdate()) updated_.push_back(node.get());
    }
    std::vector<const Node*> path;
    checkAcyclic(*root_, path);
}

void Scene::update(const FrameInput& frame) {
    for (Node* node : updated_) node->update(frame);
    // In creation order, so a chain a -> b -> c settles in one frame when
    // declared in that order (as the file reads).
    for (Connection& c : connections_) {
        if (c.from->version() == c.copiedVersion) continue;
        c.to->copyFrom(*c.from);
        c.copiedVersion = c.from->version();
    }
}

void Scene::render(DrawList& list, std::vector<SceneText>* texts) const {
    list.items.clear();
    // Grows to the largest frame once; later frames reuse the storage.
    if (list.items.capacity() < itemsSeen_) list.items.reserve(itemsSeen_);
    if (texts != nullptr) texts->clear();
    RenderState state;
    state.list = &list;
    state.texts = texts;
    state.context = &context_;
    if (context_.camera && context_.width > 0 && context_.height > 0) {
        state.projection = projectionFor(*context_.camera, context_.width, context_.height);
    }
    list.light = DirectionalLight{};
    list.projection.reset();  // a Camera node sets it; else the backend's own
    root_->render(state);
    itemsSeen_ = std::max(itemsSeen_, list.items.size());
}

}  // namespace marq::gfx::scene
