#pragma once
/// \file
/// What a Gltf node loads from a glTF 2.0 file: meshes and textures in the
/// DrawList's form, the node hierarchy of the default scene, the morph
/// targets of meshes, and the animations as keyframe tracks on node
/// translation, rotation, scale and morph weights. Morphed meshes are
/// evaluated on the CPU into a vertex buffer per node made at load, so every
/// backend draws the same vertices and nothing is allocated per frame.
/// Built without tinygltf (MARQ_WITH_GLTF off), load() says so.

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "marq/gfx/keyframes.h"
#include "marq/gfx/scene_graph.h"

namespace marq::gfx::scene {

class GltfContent {
public:
    /// One morph target of a primitive: per-vertex displacements, either
    /// list empty when the target does not move that attribute.
    struct MorphTarget {
        std::vector<Vec3f> positions;
        std::vector<Vec3f> normals;
    };
    struct Primitive {
        std::size_t mesh;  ///< into meshes() (the rest shape)
        int material;      ///< into materials(), -1: the scene's material
        std::vector<MorphTarget> targets;
        /// The file had no normals: a morph recomputes them from the faces.
        bool computedNormals = false;
    };
    struct GltfMaterial {
        Vec4f baseColor{1, 1, 1, 1};
        int texture = -1;  ///< into textures()
    };
    /// A node's local transform: a matrix, or translation * rotation * scale.
    struct Trs {
        Vec3f translation = Vec3f::Zero();
        Quatf rotation = Quatf::Identity();
        Vec3f scale = Vec3f::Ones();
    };
    struct GltfNodeData {
        std::optional<Mat4f> matrix;
        int mesh = -1;  ///< into primitives()
        std::vector<int> children;
        /// Morphed meshes only: the node's weights at weights()[firstWeight..]
        /// (one per target) and its meshes at morphedMeshes()[firstMorphed..]
        /// (one per primitive).
        std::size_t targetCount = 0;
        std::size_t firstWeight = 0;
        std::size_t firstMorphed = 0;
    };
    enum class Path { Translation, Rotation, Scale, Weights };
    struct Channel {
        int node;
        Path path;
        KeyframeTrack track;        ///< translation, rotation, scale
        WeightsTrack weightsTrack;  ///< weights
    };
    struct Animation {
        std::string name;
        std::vector<Channel> channels;
        float duration = 0;  ///< the last key time, seconds
    };

    /// Throws marq::Error naming the file and what is wrong or unsupported.
    static std::unique_ptr<GltfContent> load(const std::filesystem::path& file);

    const std::vector<Mesh>& meshes() const { return meshes_; }
    const std::vector<Texture>& textures() const { return textures_; }
    const std::vector<GltfMaterial>& materials() const { return materials_; }
    const std::vector<std::vector<Primitive>>& primitives() const { return primitives_; }
    const std::vector<GltfNodeData>& nodes() const { return nodes_; }
    const std::vector<Animation>& animations() const { return animations_; }
    /// The current morph weights of every morphed node, by firstWeight.
    std::span<const float> weights() const { return weights_; }
    /// The morphed nodes' meshes as last evaluated, by firstMorphed.
    const std::vector<Mesh>& morphedMeshes() const { return morphed_; }
    std::size_t triangleCount() const;

    /// An animation by name or decimal index; -1 for "none" or when the
    /// file has none and `selector` is empty. Throws marq::Error for a name
    /// or index the file does not have.
    int selectAnimation(const std::string& selector) const;

    /// Poses the nodes at `timeS` of animation `index` (-1: the rest pose),
    /// then applyWeights(weightOverride). Does not allocate.
    void animate(int index, float timeS, std::span<const float> weightOverride = {});
    /// The animation's weights with the first ones of every morphed node
    /// replaced by `weightOverride` (when not empty); evaluates the morphed
    /// meshes whose weights changed (bumping their stamps' revisions). Does
    /// not allocate.
    void applyWeights(std::span<const float> weightOverride);
    /// The current local transform of node `index`.
    Mat4f localMatrix(int index) const;

    /// The default scene's meshes, under the current transform.
    void render(RenderState& state) const;

private:
    void renderNode(RenderState& state, int index, const Mat4f& parent) const;
    void morph(const GltfNodeData& node);

    std::vector<Mesh> meshes_;
    std::vector<Texture> textures_;
    std::vector<GltfMaterial> materials_;
    std::vector<std::vector<Primitive>> primitives_;
    std::vector<GltfNodeData> nodes_;
    std::vector<Trs> restPose_;
    std::vector<Trs> pose_;
    std::vector<int> roots_;
    std::vector<Animation> animations_;
    std::vector<float> restWeights_;
    std::vector<float> animatedWeights_;  ///< restWeights_ with the animation applied
    std::vector<float> weights_;
    std::vector<float> appliedWeights_;  ///< what morphed_ shows; NaN before the first morph
    std::vector<Mesh> morphed_;
};

}  // namespace marq::gfx::scene
