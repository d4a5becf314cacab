// Posing and drawing what a glTF file held (the loader is gltf_loader.cpp).
#include "scene/gltf_content.h"

#include <algorithm>
#include <charconv>
#include <cmath>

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

void GltfContent::animate(int index, float timeS, std::span<const float> weightOverride) {
    // Same size, trivially copyable elements: assignment reuses the storage.
    pose_ = restPose_;
    animatedWeights_ = restWeights_;
    if (index >= 0 && static_cast<std::size_t>(index) < animations_.size()) {
        for (const Channel& channel : animations_[static_cast<std::size_t>(index)].channels) {
            const auto n = static_cast<std::size_t>(channel.node);
            Trs& trs = pose_[n];
            switch (channel.path) {
                case Path::Translation: trs.translation = sampleVec3(channel.track, timeS); break;
                case Path::Rotation: trs.rotation = sampleRotation(channel.track, timeS); break;
                case Path::Scale: trs.scale = sampleVec3(channel.track, timeS); break;
                case Path::Weights:
                    sampleWeights(channel.weightsTrack, timeS,
                                  std::span(animatedWeights_)
                                      .subspan(nodes_[n].firstWeight, nodes_[n].targetCount));
                    break;
            }
        }
    }
    applyWeights(weightOverride);
}

void GltfContent::applyWeights(std::span<const float> weightOverride) {
    weights_ = animatedWeights_;
    for (const GltfNodeData& node : nodes_) {
        if (node.targetCount == 0) continue;
        const std::size_t n = std::min(node.targetCount, weightOverride.size());
        std::copy_n(weightOverride.begin(), n, weights_.begin() + node.firstWeight);
        morph(node);
    }
}

void GltfContent::morph(const GltfNodeData& node) {
    const auto weights = std::span(weights_).subspan(node.firstWeight, node.targetCount);
    const auto applied = std::span(appliedWeights_).subspan(node.firstWeight, node.targetCount);
    if (std::equal(weights.begin(), weights.end(), applied.begin())) return;
    std::copy(weights.begin(), weights.end(), applied.begin());
    const auto& primitives = primitives_[static_cast<std::size_t>(node.mesh)];
    for (std::size_t p = 0; p < primitives.size(); ++p) {
        const Primitive& primitive = primitives[p];
        const Mesh& rest = meshes_[primitive.mesh];
        Mesh& out = morphed_[node.firstMorphed + p];
        // Same size, trivially copyable: assignment reuses the storage.
        std::copy(rest.vertices.begin(), rest.vertices.end(), out.vertices.begin());
        bool normalsMoved = false;
        for (std::size_t t = 0; t < primitive.targets.size(); ++t) {
            const float w = weights[t];
            if (w == 0.0F) continue;
            const MorphTarget& target = primitive.targets[t];
            for (std::size_t v = 0; v < target.positions.size(); ++v)
                out.vertices[v].position += w * target.positions[v];
            for (std::size_t v = 0; v < target.normals.size(); ++v)
                out.vertices[v].normal += w * target.normals[v];
            normalsMoved = normalsMoved || !target.normals.empty();
        }
        if (primitive.computedNormals) {
            // The faces turned: their normals follow (the loader's rule).
            for (Vertex& v : out.vertices) v.normal = Vec3f::Zero();
            for (std::size_t i = 0; i + 2 < out.indices.size(); i += 3) {
                Vertex& a = out.vertices[out.indices[i]];
                Vertex& b = out.vertices[out.indices[i + 1]];
                Vertex& c = out.vertices[out.indices[i + 2]];
                const Vec3f n = (b.position - a.position).cross(c.position - a.position);
                a.normal += n;
                b.normal += n;
                c.normal += n;
            }
            normalsMoved = true;
        }
        if (normalsMoved) {
            for (std::size_t v = 0; v < out.vertices.size(); ++v) {
                Vec3f& normal = out.vertices[v].normal;
                const float length = normal.norm();
                normal = length > 0 ? Vec3f(normal / length) : rest.vertices[v].normal;
            }
        }
        out.stamp.bump();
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
        const auto& primitives = primitives_[static_cast<std::size_t>(node.mesh)];
        for (std::size_t i = 0; i < primitives.size(); ++i) {
            const Primitive& p = primitives[i];
            DrawItem item;
            item.mesh = node.targetCount > 0 ? &morphed_[node.firstMorphed + i] : &meshes_[p.mesh];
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
    content_->animate(-1, 0.0F, weights.get());
    weightsVersion_ = weights.version();
}

void GltfNode::update(const FrameInput& frame) {
    if (!content_) return;
    weightsVersion_ = weights.version();
    if (animationIndex_ < 0 || !play.get()) {
        content_->animate(animationIndex_, 0.0F, weights.get());
        return;
    }
    const auto& anim = content_->animations()[static_cast<std::size_t>(animationIndex_)];
    content_->animate(animationIndex_,
                      animationTime(frame.timeS * speed.get(), anim.duration, loop.get()),
                      weights.get());
}

void GltfNode::render(RenderState& state) const {
    if (!content_) return;
    if (weights.version() != weightsVersion_) {
        // Set by a connection after update() (connections run after the
        // animations): evaluate the morph with this frame's weights.
        content_->applyWeights(weights.get());
        weightsVersion_ = weights.version();
    }
    content_->render(state);
}

}  // namespace marq::gfx::scene
