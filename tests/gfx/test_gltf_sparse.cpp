// glTF 2.0 sparse accessors (spec 3.6.2.3), as Blender writes morph
// targets: a file whose morph target deltas, normals and one base position
// are sparse loads to the same meshes and targets as the same data written
// densely; broken sparse data names the file and the reason.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "scene/gltf_content.h"
#include "support/base64.h"
#include "support/scratch_dir.h"

namespace marq::gfx::scene {
namespace {

using marq::testing::base64;

/// One buffer, one buffer view per block; JSON written by hand so each test
/// says exactly what the file holds.
class GltfWriter {
public:
    int floats(const std::vector<float>& values) {
        return block(values.data(), values.size() * sizeof(float));
    }
    int ushorts(const std::vector<std::uint16_t>& values) {
        return block(values.data(), values.size() * sizeof(std::uint16_t));
    }
    int ubytes(const std::vector<std::uint8_t>& values) {
        return block(values.data(), values.size());
    }
    int uints(const std::vector<std::uint32_t>& values) {
        return block(values.data(), values.size() * sizeof(std::uint32_t));
    }
    /// An accessor (JSON object text); returns its index.
    int accessor(const std::string& json) {
        accessors_.push_back(json);
        return static_cast<int>(accessors_.size()) - 1;
    }
    std::filesystem::path write(const std::string& name, const std::string& attributes,
                                const std::string& targets, int indices) const {
        std::string views, list;
        for (const auto& v : views_) views += (views.empty() ? "" : ",") + v;
        for (const auto& a : accessors_) list += (list.empty() ? "" : ",") + a;
        const std::string json =
            R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
            R"("nodes":[{"name":"sheet","mesh":0}],)"
            R"("meshes":[{"name":"sheet","weights":[0.5],"primitives":[{"attributes":)" +
            attributes + R"(,"indices":)" + std::to_string(indices) + R"(,"targets":[)" + targets +
            R"(]}]}],"buffers":[{"byteLength":)" + std::to_string(bytes_.size()) +
            R"(,"uri":"data:application/octet-stream;base64,)" + base64(bytes_) +
            R"("}],"bufferViews":[)" + views + R"(],"accessors":[)" + list + "]}";
        const auto dir = marq::testing::scratchDirectory() / "marq_gltf_sparse";
        std::filesystem::create_directories(dir);
        std::ofstream(dir / name) << json;
        return dir / name;
    }

private:
    int block(const void* data, std::size_t size) {
        while (bytes_.size() % 4 != 0) bytes_.push_back(0);
        const std::size_t offset = bytes_.size();
        bytes_.resize(offset + size);
        std::memcpy(bytes_.data() + offset, data, size);
        views_.push_back(R"({"buffer":0,"byteOffset":)" + std::to_string(offset) +
                         R"(,"byteLength":)" + std::to_string(size) + "}");
        return static_cast<int>(views_.size()) - 1;
    }
    std::vector<std::uint8_t> bytes_;
    std::vector<std::string> views_;
    std::vector<std::string> accessors_;
};

std::string vec3(int count, int view) {
    return R"({"componentType":5126,"type":"VEC3","count":)" + std::to_string(count) +
           (view >= 0 ? R"(,"bufferView":)" + std::to_string(view) : std::string()) + "}";
}

/// A vec3 accessor of `count` elements over `view` (-1: none) with a
/// sparse part: indices in `indexView` of `indexType`, values in `valueView`.
std::string sparseVec3(int count, int view, int sparseCount, int indexView, int indexType,
                       int valueView) {
    std::string dense = vec3(count, view);
    dense.pop_back();
    return dense + R"(,"sparse":{"count":)" + std::to_string(sparseCount) +
           R"(,"indices":{"bufferView":)" + std::to_string(indexView) + R"(,"componentType":)" +
           std::to_string(indexType) + R"(},"values":{"bufferView":)" + std::to_string(valueView) +
           "}}}";
}

// A unit quad in z = 0: 4 vertices, 2 triangles.
const std::vector<float> kPositions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<float> kNormals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
const std::vector<std::uint16_t> kIndices = {0, 1, 2, 0, 2, 3};
// The morph target moves vertices 1 and 3 and tilts the normal of vertex 2.
const std::vector<float> kDeltas = {0, 0, 0, 0, 0, 0.5F, 0, 0, 0, 0.25F, 0, -1};
const std::vector<float> kNormalDeltas = {0, 0, 0, 0, 0, 0, 0.5F, 0, -0.25F, 0, 0, 0};
// One base position replaced by the sparse part: vertex 2 at (1, 1.5, 0).
const std::vector<float> kMoved = {1, 1.5F, 0};

std::filesystem::path denseFile() {
    GltfWriter w;
    std::vector<float> positions = kPositions;
    std::copy(kMoved.begin(), kMoved.end(), positions.begin() + 6);
    const int p = w.accessor(vec3(4, w.floats(positions)));
    const int n = w.accessor(vec3(4, w.floats(kNormals)));
    const int i = w.accessor(R"({"componentType":5123,"type":"SCALAR","count":6,"bufferView":)" +
                             std::to_string(w.ushorts(kIndices)) + "}");
    const int t = w.accessor(vec3(4, w.floats(kDeltas)));
    const int tn = w.accessor(vec3(4, w.floats(kNormalDeltas)));
    return w.write(
        "dense.gltf",
        R"({"POSITION":)" + std::to_string(p) + R"(,"NORMAL":)" + std::to_string(n) + "}",
        R"({"POSITION":)" + std::to_string(t) + R"(,"NORMAL":)" + std::to_string(tn) + "}", i);
}

struct SparseParts {
    int count = 2;                                // of the morph target's sparse part
    std::vector<std::uint16_t> indices = {1, 3};  // which vertices it moves
    int indexType = 5123;                         // unsigned short
    std::vector<float> values = {0, 0, 0.5F, 0.25F, 0, -1};
};

std::filesystem::path sparseFile(const std::string& name, const SparseParts& parts = {}) {
    GltfWriter w;
    // Base positions: dense, with vertex 2 replaced (uint indices).
    const int positions = w.floats(kPositions);
    const int movedAt = w.uints({2});
    const int moved = w.floats(kMoved);
    const int p = w.accessor(sparseVec3(4, positions, 1, movedAt, 5125, moved));
    const int n = w.accessor(vec3(4, w.floats(kNormals)));
    const int i = w.accessor(R"({"componentType":5123,"type":"SCALAR","count":6,"bufferView":)" +
                             std::to_string(w.ushorts(kIndices)) + "}");
    // Morph target: no buffer view (zeros), the moved vertices sparse.
    const int deltaAt =
        parts.indexType == 5126
            ? w.floats(std::vector<float>(parts.indices.begin(), parts.indices.end()))
            : w.ushorts(parts.indices);
    const int deltas = w.floats(parts.values);
    const int t = w.accessor(sparseVec3(4, -1, parts.count, deltaAt, parts.indexType, deltas));
    // Normal deltas: one entry, unsigned byte indices.
    const int normalAt = w.ubytes({2});
    const int normalDeltas = w.floats({0.5F, 0, -0.25F});
    const int tn = w.accessor(sparseVec3(4, -1, 1, normalAt, 5121, normalDeltas));
    return w.write(
        name, R"({"POSITION":)" + std::to_string(p) + R"(,"NORMAL":)" + std::to_string(n) + "}",
        R"({"POSITION":)" + std::to_string(t) + R"(,"NORMAL":)" + std::to_string(tn) + "}", i);
}

bool hasGltf() {
    try {
        (void)GltfContent::load(denseFile());
        return true;
    } catch (const Error& e) {
        return std::string(e.what()).find("no glTF support") == std::string::npos;
    }
}

TEST(GltfSparse, SparseMorphTargetsLoadAsTheirDenseEquivalent) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    const auto dense = GltfContent::load(denseFile());
    const auto sparse = GltfContent::load(sparseFile("sparse.gltf"));
    ASSERT_EQ(dense->meshes().size(), 1U);
    ASSERT_EQ(sparse->meshes().size(), 1U);
    const Mesh& a = dense->meshes()[0];
    const Mesh& b = sparse->meshes()[0];
    ASSERT_EQ(a.vertices.size(), 4U);
    ASSERT_EQ(b.vertices.size(), 4U);
    EXPECT_EQ(a.indices, b.indices);
    for (std::size_t v = 0; v < 4; ++v) {
        EXPECT_EQ(a.vertices[v].position, b.vertices[v].position) << "vertex " << v;
        EXPECT_EQ(a.vertices[v].normal, b.vertices[v].normal) << "vertex " << v;
    }
    EXPECT_EQ(b.vertices[2].position, Vec3f(1, 1.5F, 0));  // the sparse base override

    const auto& ta = dense->primitives()[0][0].targets;
    const auto& tb = sparse->primitives()[0][0].targets;
    ASSERT_EQ(ta.size(), 1U);
    ASSERT_EQ(tb.size(), 1U);
    EXPECT_EQ(ta[0].positions, tb[0].positions);
    EXPECT_EQ(ta[0].normals, tb[0].normals);
    EXPECT_EQ(tb[0].positions[0], Vec3f::Zero());  // untouched vertices: zero deltas
    EXPECT_EQ(tb[0].positions[3], Vec3f(0.25F, 0, -1));
    EXPECT_EQ(tb[0].normals[2], Vec3f(0.5F, 0, -0.25F));
}

TEST(GltfSparse, BadSparseDataNamesTheFileAndTheReason) {
    if (!hasGltf()) GTEST_SKIP() << "built without MARQ_WITH_GLTF";
    struct Case {
        std::string name;
        SparseParts parts;
        std::string reason;
    };
    SparseParts outOfRange;
    outOfRange.indices = {1, 4};
    SparseParts wrongType;
    wrongType.indexType = 5126;
    SparseParts tooMany;
    tooMany.count = 5;
    tooMany.indices = {0, 1, 2, 3, 3};
    tooMany.values.resize(15);
    SparseParts unordered;
    unordered.indices = {3, 1};
    SparseParts shortValues;
    shortValues.values.resize(3);
    const std::string where = "mesh 0 \"sheet\": morph target 0 POSITION: sparse accessor: ";
    const std::vector<Case> cases{
        {"out_of_range.gltf", outOfRange,
         where + "index 4 (entry 1) is out of range: the accessor has 4 elements"},
        {"wrong_type.gltf", wrongType,
         where + "indices have component type 5126, expected unsigned byte (5121), short "
                 "(5123) or int (5125)"},
        {"too_many.gltf", tooMany, where + "count 5 is not 1..4 (the accessor has 4 elements)"},
        {"unordered.gltf", unordered,
         where + "indices must strictly increase, entry 1 is 1 after 3"},
        {"short_values.gltf", shortValues,
         "morph target 0 POSITION: sparse accessor values: 24 bytes at offset 0 read past "
         "buffer view"},
    };
    for (const Case& c : cases) {
        const auto file = sparseFile(c.name, c.parts);
        try {
            (void)GltfContent::load(file);
            ADD_FAILURE() << c.name << " was accepted";
        } catch (const Error& e) {
            const std::string message = e.what();
            EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0U) << message;
            EXPECT_NE(message.find(c.reason), std::string::npos)
                << c.name << ": got \"" << message << "\"";
        }
    }
}

}  // namespace
}  // namespace marq::gfx::scene
