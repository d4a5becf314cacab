// Posing and drawing what a glTF file held (the loader is gltf_loader.cpp).
#include "scene/gltf_content.h"

#include <charconv>

#include "marq/base/error.h"
#include "marq/gfx/scene_nodes.h"

namespace marq::gfx::scene {

std::size_t GltfContent::triangleCount() const {
    std::size_t count = 0;
    for (const Mesh& mesh : meshes_) count += mesh.indices.size() / 3;
    return count;
}

int GltfContent::selectAnimation(const std::string& selector) const {
    if (selector == "none") return -1;
    if (selector.empty()) return animations_.empty() ? -1 : 0;
    for (std::size_t i = 0; i < animations_.size(); ++i) {
        if (animations_[i].name == selector) return static_cast<int>(i);
    }
    int index = -1;
    const char* last = selector.data() + selector.size();
    const auto [ptr, ec] = std::from_chars(selector.data(), last, index);
    if (ec == std::errc() && ptr == last && index >= 0 &&
        static_cast<std::size_t>(index) < animations_.size()) {
        return index;
    }
    std::string names;
    for (std::size_t i = 0; i < animations_.size(); ++i) {
        names += (i == 0 ? "" : ", ") + std::to_string(i) + " \"" + animations_[i].name + "\"";
    }
    throw Error("no animation \"" + selector + "\" (the file has " +
                (names.empty() ? std::string("none") : names) + ")");
}

void GltfContent::animate(int index, float timeS) {
    // Same size, trivially copyable elements: assignment reuses the storage.
    pose_ = restPose_;
    if (index < 0 || static_cast<std::size_t>(index) >= animations_.size()) return;
    for (const Channel& channel : animations_[static_cast<std::size_t>(index)].channels) {
        Trs& trs = pose_[static_cast<std::size_t>(channel.node)];
        switch (channel.path) {
            case Path::Translation: trs.translation = sampleVec3(channel.track, timeS); break;
            case Path::Rotation: trs.rotation = sampleRotation(channel.track, timeS); break;
            case Path::Scale: trs.scale = sampleVec3(channel.track, timeS); break;
        }
    }
}

Mat4f GltfContent::localMatrix(int index) const {
    const auto i = static_cast<std::size_t>(index);
    if (nodes_[i].matrix) return *nodes_[i].matrix;
    const Trs& trs = pose_[i];
    return (Eigen::Translation3f(trs.translation) * trs.rotation * Eigen::Scaling(trs.scale))
        .matrix();
}

void GltfContent::render(RenderState& state) const {
    for (const int root : roots_) renderNode(state, root, state.modelView);
}

void GltfContent::renderNode(RenderState& state, int index, const Mat4f& parent) const {
    const Mat4f modelView = parent * localMatrix(index);
    const GltfNodeData& node = nodes_[static_cast<std::size_t>(index)];
    if (node.mesh >= 0 && state.list != nullptr) {
        for (const Primitive& p : primitives_[static_cast<std::size_t>(node.mesh)]) {
            DrawItem item;
            item.mesh = &meshes_[p.mesh];
            item.modelView = modelView;
            item.material = state.material;
            if (p.material >= 0) {
                const GltfMaterial& m = materials_[static_cast<std::size_t>(p.material)];
                item.material.diffuse = m.baseColor;
                item.material.texture =
                    m.texture >= 0 ? &textures_[static_cast<std::size_t>(m.texture)] : nullptr;
            }
            state.list->items.push_back(item);
        }
    }
    for (const int child : node.children) renderNode(state, child, modelView);
}

GltfNode::GltfNode() = default;
GltfNode::~GltfNode() = default;

void GltfNode::prepare(const PrepareContext& context) {
    if (file.get().empty()) throw Error("field file is empty: a Gltf node needs a glTF file");
    std::filesystem::path path = file.get();
    if (path.is_relative()) path = context.directory / path;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw Error("glTF file \"" + file.get() + "\" not found (looked for " + path.string() +
                    ")");
    }
    content_ = GltfContent::load(path);
    animationIndex_ = content_->selectAnimation(animation.get());
    content_->animate(-1, 0.0F);
}

void GltfNode::update(const FrameInput& frame) {
    if (!content_) return;
    if (animationIndex_ < 0 || !play.get()) {
        content_->animate(animationIndex_, 0.0F);
        return;
    }
    const auto& anim = content_->animations()[static_cast<std::size_t>(animationIndex_)];
    content_->animate(animationIndex_,
                      animationTime(frame.timeS * speed.get(), anim.duration, loop.get()));
}

void GltfNode::render(RenderState& state) const {
    if (content_) content_->render(state);
}

}  // namespace marq::gfx::scene
