// The XML scene file reader: pass 1 makes every node and sets its fields,
// pass 2 resolves USE and Connect, then the nodes are prepared (glTF files
// loaded). The attribute reader (xml/reader.h, shared with UI files) gives
// every message its line.
#include "marq/gfx/scene_file.h"

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "marq/base/error.h"
#include "xml/reader.h"

namespace marq::gfx::scene {
namespace {

constexpr std::string_view kUse = "USE";
constexpr std::string_view kConnect = "Connect";
// Loading and traversal recurse per level; a limit far above any real scene
// keeps a hostile or broken file from exhausting the stack.
constexpr int kMaxDepth = 256;

std::string fieldNames(const Node& node) {
    std::string names;
    for (const Field* f : node.fields()) names += (names.empty() ? "" : ", ") + f->name();
    return names.empty() ? "none" : names;
}

std::string knownTypes() {
    std::string names;
    for (const std::string& n : nodeTypeNames()) names += (names.empty() ? "" : ", ") + n;
    return names + ", plus USE and Connect";
}

class Loader {
public:
    Loader(std::string_view text, std::filesystem::path file, const SceneContext& context)
        : xml_(text, std::move(file)), context_(context) {}

    std::unique_ptr<Scene> load() {
        const pugi::xml_node top = xml_.root();
        if (!top) xml_.failAt(0, "no root element: a scene file is <Scene> ... </Scene>");
        if (std::string_view(top.name()) != "Scene") {
            fail(top, "the root element is <" + std::string(top.name()) + ">, expected <Scene>");
        }
        for (const pugi::xml_attribute a : top.attributes()) {
            fail(top, "<Scene> has no field \"" + std::string(a.name()) + "\"");
        }
        scene_ = std::make_unique<Scene>(context_);
        lineOf_[&scene_->root()] = lineOf(top);
        buildChildren(top, scene_->root(), 1);
        resolveUses();
        resolveConnections();
        PrepareContext prepare;
        prepare.directory = xml_.file().parent_path();
        prepare.context = &scene_->context();
        try {
            scene_->prepare(prepare);
        } catch (const NodeError& e) {
            const auto line = lineOf_.find(&e.node());
            throw Error::atLine(xml_.file(), line == lineOf_.end() ? 0 : line->second, e.reason());
        }
        return std::move(scene_);
    }

private:
    struct PendingUse {
        Node* parent;
        std::string name;
        int line;
    };
    struct PendingConnection {
        std::string from, to;
        int line;
    };
    struct FieldRef {
        Node* node;
        Field* field;
    };

    [[noreturn]] void fail(const pugi::xml_node& element, const std::string& what) const {
        xml_.fail(element, what);
    }
    int lineOf(const pugi::xml_node& element) const { return xml_.lineOf(element); }

    void buildChildren(const pugi::xml_node& element, Node& parent, int depth) {
        for (const pugi::xml_node child : element.children()) {
            if (child.type() == pugi::node_pcdata || child.type() == pugi::node_cdata) {
                const std::string_view value = child.value();
                if (value.find_first_not_of(" \t\r\n") != std::string_view::npos) {
                    fail(child, "unexpected text \"" + std::string(value) +
                                    "\": fields are attributes (name=\"value\")");
                }
                continue;
            }
            if (child.type() != pugi::node_element) continue;
            if (depth >= kMaxDepth) {
                fail(child, "nodes nested deeper than " + std::to_string(kMaxDepth) + " levels");
            }
            build(child, parent, depth);
        }
    }

    void build(const pugi::xml_node& element, Node& parent, int depth) {
        const std::string_view type = element.name();
        if (type == kUse) {
            static constexpr std::array<std::string_view, 1> kUseAttributes = {"node"};
            xml_.checkAttributes(element, kUseAttributes);
            const std::string name = element.attribute("node").value();
            if (name.empty()) fail(element, "<USE> needs node=\"NAME\" (a DEF elsewhere)");
            requireGroup(element, parent);
            if (element.first_child()) fail(element, "<USE> cannot have children");
            uses_.push_back({&parent, name, lineOf(element)});
            return;
        }
        if (type == kConnect) {
            static constexpr std::array<std::string_view, 2> kConnectAttributes = {"from", "to"};
            xml_.checkAttributes(element, kConnectAttributes);
            PendingConnection c{element.attribute("from").value(), element.attribute("to").value(),
                                lineOf(element)};
            if (c.from.empty() || c.to.empty()) {
                fail(element, "<Connect> needs from=\"NODE.FIELD\" and to=\"NODE.FIELD\"");
            }
            connections_.push_back(std::move(c));
            return;
        }
        std::unique_ptr<Node> made = createNode(type);
        if (!made) {
            fail(element, "unknown node <" + std::string(type) + "> (known: " + knownTypes() + ")");
        }
        requireGroup(element, parent);
        Node& node = scene_->adopt(std::move(made));
        lineOf_[&node] = lineOf(element);
        for (const pugi::xml_attribute a : element.attributes()) {
            const std::string_view name = a.name();
            if (name == "DEF") {
                define(element, node, a.value());
                continue;
            }
            Field* f = node.field(name);
            if (f == nullptr) {
                fail(element, "<" + std::string(type) + "> has no field \"" + std::string(name) +
                                  "\" (fields: " + fieldNames(node) + ")");
            }
            try {
                f->set(a.value());
            } catch (const Error& e) {
                fail(element, "<" + std::string(type) + "> field " + f->name() + ": " + e.what());
            }
        }
        parent.addChild(node);
        buildChildren(element, node, depth + 1);
    }

    void requireGroup(const pugi::xml_node& element, const Node& parent) {
        if (!parent.isGroup()) {
            fail(element, "<" + std::string(parent.typeName()) +
                              "> is not a group and cannot hold <" + element.name() +
                              "> (groups: Group, Separator, Switch, Billboard)");
        }
    }

    void define(const pugi::xml_node& element, Node& node, std::string_view name) {
        if (name.empty() || name.find('.') != std::string_view::npos) {
            fail(element, "DEF \"" + std::string(name) +
                              "\" must be a non-empty name without '.' (connections are "
                              "written NODE.FIELD)");
        }
        const auto [it, added] = defs_.emplace(std::string(name), &node);
        if (!added) {
            fail(element, "DEF \"" + std::string(name) + "\" is already used on line " +
                              std::to_string(lineOf_.at(it->second)));
        }
        node.setName(std::string(name));
    }

    void resolveUses() {
        for (const PendingUse& use : uses_) {
            const auto found = defs_.find(use.name);
            if (found == defs_.end()) {
                throw Error::atLine(
                    xml_.file(), use.line,
                    "USE of \"" + use.name + "\": no node has DEF=\"" + use.name + "\"");
            }
            use.parent->addChild(*found->second);
        }
    }

    FieldRef fieldRef(const std::string& ref, const char* role, int line) const {
        const std::size_t dot = ref.find('.');
        if (dot == std::string::npos || dot == 0 || dot + 1 == ref.size()) {
            throw Error::atLine(xml_.file(), line,
                                std::string("connection ") + role + " \"" + ref +
                                    "\": expected NODE.FIELD (a DEF name and one of its fields)");
        }
        const std::string nodeName = ref.substr(0, dot);
        const std::string fieldName = ref.substr(dot + 1);
        const auto found = defs_.find(nodeName);
        if (found == defs_.end()) {
            throw Error::atLine(xml_.file(), line,
                                std::string("connection ") + role + " \"" + ref +
                                    "\": no node has DEF=\"" + nodeName + "\"");
        }
        Field* f = found->second->field(fieldName);
        if (f == nullptr) {
            throw Error::atLine(xml_.file(), line,
                                std::string("connection ") + role + " \"" + ref + "\": <" +
                                    std::string(found->second->typeName()) + "> has no field \"" +
                                    fieldName + "\" (fields: " + fieldNames(*found->second) + ")");
        }
        return {found->second, f};
    }

    void resolveConnections() {
        for (const PendingConnection& c : connections_) {
            const FieldRef from = fieldRef(c.from, "from", c.line);
            const FieldRef to = fieldRef(c.to, "to", c.line);
            try {
                scene_->connect(*from.field, *to.field);
            } catch (const Error& e) {
                throw Error::atLine(xml_.file(), c.line,
                                    "connection " + c.from + " -> " + c.to + ": " + e.what());
            }
        }
    }

    xml::Reader xml_;
    SceneContext context_;
    std::unique_ptr<Scene> scene_;
    std::map<std::string, Node*, std::less<>> defs_;
    std::map<const Node*, int> lineOf_;
    std::vector<PendingUse> uses_;
    std::vector<PendingConnection> connections_;
};

}  // namespace

std::unique_ptr<Scene> loadSceneText(std::string_view xml, const std::filesystem::path& file,
                                     const SceneContext& context) {
    return Loader(xml, file, context).load();
}

std::unique_ptr<Scene> loadSceneFile(const std::filesystem::path& file,
                                     const SceneContext& context) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw Error::inFile(file, std::string("cannot open scene file: ") + std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error::inFile(file, "cannot read scene file");
    const std::string contents = text.str();
    return loadSceneText(contents, file, context);
}

}  // namespace marq::gfx::scene
