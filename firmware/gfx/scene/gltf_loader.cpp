// glTF 2.0 through tinygltf (Debian's libtinygltf): accessors to marq
// meshes, images to textures (marq's own image loader, scene/gltf_images.h),
// animation samplers to keyframe tracks.
#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "scene/gltf_content.h"
#include "scene/gltf_images.h"

namespace marq::gfx::scene {
namespace {

class Reader {
public:
    Reader(const tinygltf::Model& model, std::filesystem::path file)
        : model_(model), file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& what) const { throw Error::inFile(file_, what); }

    const tinygltf::Accessor& accessor(int index, const char* what) const {
        if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
            fail(std::string(what) + ": accessor " + std::to_string(index) + " does not exist");
        }
        return model_.accessors[static_cast<std::size_t>(index)];
    }

    /// `components` floats per element (normalized integers are scaled to
    /// [0,1] or [-1,1] as the glTF spec says).
    std::vector<float> floats(const tinygltf::Accessor& a, int components, const char* what) const {
        const int have = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
        if (have != components) {
            fail(std::string(what) + ": expected " + std::to_string(components) +
                 " components per element, the accessor has " + std::to_string(have));
        }
        std::vector<float> out(a.count * static_cast<std::size_t>(components));
        const int size =
            tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
        const auto elementSize = static_cast<std::size_t>(size) * components;
        const auto read = [&](const std::uint8_t* element, std::size_t i) {
            for (int c = 0; c < components; ++c) {
                out[i * components + c] = component(element + static_cast<std::ptrdiff_t>(c) * size,
                                                    a.componentType, a.normalized, what);
            }
        };
        // Without a buffer view the elements start as zeros (the spec), which
        // is how Blender writes sparse morph targets.
        if (a.bufferView >= 0) {
            const std::uint8_t* base = bytes(a, elementSize, what);
            const std::size_t stride = strideOf(a, elementSize);
            for (std::size_t i = 0; i < a.count; ++i) read(base + i * stride, i);
        }
        if (a.sparse.isSparse) {
            if (size <= 0) {
                fail(std::string(what) + ": component type " + std::to_string(a.componentType) +
                     " is not supported");
            }
            const Sparse sparse = sparseOf(a, elementSize, what);
            for (std::size_t k = 0; k < sparse.indices.size(); ++k)
                read(sparse.values + k * elementSize, sparse.indices[k]);
        }
        return out;
    }

    std::vector<std::uint32_t> indices(const tinygltf::Accessor& a) const {
        const int size =
            tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
        if (a.type != TINYGLTF_TYPE_SCALAR ||
            (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
             a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
            fail("indices must be unsigned byte, short or int scalars");
        }
        std::vector<std::uint32_t> out(a.count);
        if (a.bufferView >= 0) {
            const std::uint8_t* base = bytes(a, static_cast<std::size_t>(size), "indices");
            const std::size_t stride = strideOf(a, static_cast<std::size_t>(size));
            for (std::size_t i = 0; i < a.count; ++i) out[i] = unsignedAt(base + i * stride, size);
        }
        if (a.sparse.isSparse) {
            const Sparse sparse = sparseOf(a, static_cast<std::size_t>(size), "indices");
            for (std::size_t k = 0; k < sparse.indices.size(); ++k) {
                out[sparse.indices[k]] =
                    unsignedAt(sparse.values + k * static_cast<std::size_t>(size), size);
            }
        }
        return out;
    }

private:
    static std::uint32_t unsignedAt(const std::uint8_t* p, int size) {
        std::uint32_t v = 0;
        if (size == 1) v = *p;
        if (size == 2) v = static_cast<std::uint32_t>(p[0] | (p[1] << 8));
        if (size == 4) std::memcpy(&v, p, 4);
        return v;
    }

    /// accessor.sparse: which elements it replaces and where their new
    /// values start (tightly packed, the accessor's own type).
    struct Sparse {
        std::vector<std::size_t> indices;
        const std::uint8_t* values = nullptr;
    };

    /// Checks accessor.sparse against the spec (glTF 2.0, 3.6.2.3): count
    /// 1..accessor count, unsigned byte/short/int indices that strictly
    /// increase and stay below the accessor's count, both arrays inside
    /// their buffer views.
    Sparse sparseOf(const tinygltf::Accessor& a, std::size_t elementSize,
                    const std::string& what) const {
        const auto& s = a.sparse;
        const std::string where = what + ": sparse accessor";
        if (s.count < 1 || static_cast<std::size_t>(s.count) > a.count) {
            fail(where + ": count " + std::to_string(s.count) + " is not 1.." +
                 std::to_string(a.count) + " (the accessor has " + std::to_string(a.count) +
                 " elements)");
        }
        const auto count = static_cast<std::size_t>(s.count);
        const int type = s.indices.componentType;
        if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
            fail(where + ": indices have component type " + std::to_string(type) +
                 ", expected unsigned byte (5121), short (5123) or int (5125)");
        }
        const int indexSize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(type));
        const std::uint8_t* indexBytes =
            viewBytes(s.indices.bufferView, s.indices.byteOffset,
                      count * static_cast<std::size_t>(indexSize), where + " indices");
        Sparse out;
        out.indices.resize(count);
        for (std::size_t k = 0; k < count; ++k) {
            const std::uint32_t index =
                unsignedAt(indexBytes + k * static_cast<std::size_t>(indexSize), indexSize);
            if (index >= a.count) {
                fail(where + ": index " + std::to_string(index) + " (entry " + std::to_string(k) +
                     ") is out of range: the accessor has " + std::to_string(a.count) +
                     " elements");
            }
            if (k > 0 && index <= out.indices[k - 1]) {
                fail(where + ": indices must strictly increase, entry " + std::to_string(k) +
                     " is " + std::to_string(index) + " after " +
                     std::to_string(out.indices[k - 1]));
            }
            out.indices[k] = index;
        }
        out.values = viewBytes(s.values.bufferView, s.values.byteOffset, count * elementSize,
                               where + " values");
        return out;
    }

    /// `length` bytes at `offset` in a buffer view, all inside it and its buffer.
    const std::uint8_t* viewBytes(int viewIndex, int offset, std::size_t length,
                                  const std::string& what) const {
        if (viewIndex < 0 || static_cast<std::size_t>(viewIndex) >= model_.bufferViews.size()) {
            fail(what + ": buffer view " + std::to_string(viewIndex) + " does not exist");
        }
        const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(viewIndex)];
        if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model_.buffers.size()) {
            fail(what + ": buffer " + std::to_string(view.buffer) + " does not exist");
        }
        const tinygltf::Buffer& buffer = model_.buffers[static_cast<std::size_t>(view.buffer)];
        const auto start = static_cast<std::size_t>(std::max(offset, 0));
        if (offset < 0 || start + length > view.byteLength ||
            view.byteOffset + start + length > buffer.data.size()) {
            fail(what + ": " + std::to_string(length) + " bytes at offset " +
                 std::to_string(offset) + " read past buffer view " + std::to_string(viewIndex) +
                 " (" + std::to_string(view.byteLength) + " bytes)");
        }
        return buffer.data.data() + view.byteOffset + start;
    }

    const std::uint8_t* bytes(const tinygltf::Accessor& a, std::size_t elementSize,
                              const char* what) const {
        if (a.bufferView < 0 ||
            static_cast<std::size_t>(a.bufferView) >= model_.bufferViews.size()) {
            fail(std::string(what) + ": buffer view " + std::to_string(a.bufferView) +
                 " does not exist");
        }
        const tinygltf::BufferView& view =
            model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
        if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model_.buffers.size()) {
            fail(std::string(what) + ": buffer " + std::to_string(view.buffer) + " does not exist");
        }
        const tinygltf::Buffer& buffer = model_.buffers[static_cast<std::size_t>(view.buffer)];
        const std::size_t stride = strideOf(a, elementSize);
        const std::size_t start = view.byteOffset + a.byteOffset;
        const std::size_t end = a.count == 0 ? start : start + (a.count - 1) * stride + elementSize;
        if (end > view.byteOffset + view.byteLength || end > buffer.data.size()) {
            fail(std::string(what) + ": accessor reads past its buffer (" + std::to_string(end) +
                 " > " + std::to_string(buffer.data.size()) + " bytes)");
        }
        return buffer.data.data() + start;
    }

    std::size_t strideOf(const tinygltf::Accessor& a, std::size_t elementSize) const {
        const tinygltf::BufferView& view =
            model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
        return view.byteStride != 0 ? view.byteStride : elementSize;
    }

    float component(const std::uint8_t* p, int type, bool normalized, const char* what) const {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float f = 0;
                std::memcpy(&f, p, 4);
                return f;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0F : *p;
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const auto v = static_cast<std::int8_t>(*p);
                return normalized ? std::max(v / 127.0F, -1.0F) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t v = 0;
                std::memcpy(&v, p, 2);
                return normalized ? v / 65535.0F : v;
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t v = 0;
                std::memcpy(&v, p, 2);
                return normalized ? std::max(v / 32767.0F, -1.0F) : v;
            }
            default: break;
        }
        fail(std::string(what) + ": component type " + std::to_string(type) + " is not supported");
    }

    const tinygltf::Model& model_;
    std::filesystem::path file_;
};

Texture textureFrom(const tinygltf::Image& image, const Reader& reader) {
    if (image.bits != 8 || image.component < 1 || image.component > 4 || image.width <= 0 ||
        image.height <= 0 ||
        image.image.size() <
            static_cast<std::size_t>(image.width) * image.height * image.component) {
        reader.fail("image \"" + image.name + "\": only 8-bit images are supported");
    }
    Texture texture;
    texture.width = image.width;
    texture.height = image.height;
    texture.texels.resize(static_cast<std::size_t>(image.width) * image.height);
    const auto n = static_cast<std::size_t>(image.component);
    for (std::size_t i = 0; i < texture.texels.size(); ++i) {
        const std::uint8_t* p = &image.image[i * n];
        const Argb r = p[0];
        const Argb g = n >= 3 ? p[1] : r;
        const Argb b = n >= 3 ? p[2] : r;
        const Argb a = n == 4 ? p[3] : (n == 2 ? p[1] : 255);
        texture.texels[i] = (a << 24) | (r << 16) | (g << 8) | b;
    }
    return texture;
}

/// `image 2 "name"`, for messages (names are optional in glTF).
std::string imageLabel(int index, const tinygltf::Image& image) {
    return "image " + std::to_string(index) + (image.name.empty() ? "" : " \"" + image.name + "\"");
}

/// What marq's image loader reads besides the bytes: the model being parsed,
/// whose buffers and buffer views tinygltf has read before its images.
struct ImageLoading {
    const tinygltf::Model* model;
};

/// An image in a buffer view must lie inside its buffer: tinygltf 2.7 hands
/// the loader &buffer.data[byteOffset] and the view's length unchecked.
void checkImageView(const tinygltf::Model& model, const tinygltf::Image& image) {
    const auto& view = model.bufferViews[static_cast<std::size_t>(image.bufferView)];
    const auto& buffer = model.buffers[static_cast<std::size_t>(view.buffer)];
    if (view.byteOffset > buffer.data.size() ||
        view.byteLength > buffer.data.size() - view.byteOffset ||
        view.byteLength > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        throw Error("buffer view " + std::to_string(image.bufferView) + " (bytes " +
                    std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                    ") lies outside buffer " + std::to_string(view.buffer) + " (" +
                    std::to_string(buffer.data.size()) + " bytes)");
    }
}

/// tinygltf's image callback (TinyGLTF::SetImageLoader) instead of its
/// stb_image default: the size is read from the header and checked before
/// decoding (scene/gltf_images.h). PNG decodes through libpng; a JPEG whose
/// header passed goes to tinygltf's stb_image loader, which the JPEG's
/// signature confines to its JPEG decoder, whose buffers the checked size
/// bounds. Refusals go to `err` as "image N "name": why".
bool loadImage(tinygltf::Image* image, int index, std::string* err, std::string* warn,
               int wantWidth, int wantHeight, const unsigned char* bytes, int size, void* context) {
    try {
        const auto& loading = *static_cast<const ImageLoading*>(context);
        if (image->bufferView >= 0) checkImageView(*loading.model, *image);
        const std::span<const std::uint8_t> data(bytes,
                                                 size > 0 ? static_cast<std::size_t>(size) : 0U);
        const ImageHeader header = readImageHeader(data);
        if ((wantWidth > 0 && wantWidth != header.width) ||
            (wantHeight > 0 && wantHeight != header.height)) {
            throw Error("the glTF says " + std::to_string(wantWidth) + " x " +
                        std::to_string(wantHeight) + " pixels, the image's header " +
                        std::to_string(header.width) + " x " + std::to_string(header.height));
        }
        if (header.format == ImageFormat::Jpeg) {
            return tinygltf::LoadImageData(image, index, err, warn, wantWidth, wantHeight, bytes,
                                           size, nullptr);
        }
        RgbaImage rgba = decodePng(data, header);
        image->width = rgba.width;
        image->height = rgba.height;
        image->component = 4;
        image->bits = 8;
        image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
        image->image = std::move(rgba.rgba);
        return true;
    } catch (const Error& e) {
        if (err != nullptr) *err += imageLabel(index, *image) + ": " + e.what() + "\n";
        return false;
    }
}

/// `mesh 2 "name"`, for messages (names are optional in glTF).
std::string meshLabel(std::size_t index, const std::string& name) {
    return "mesh " + std::to_string(index) + (name.empty() ? "" : " \"" + name + "\"");
}

/// A primitive's morph targets (POSITION and NORMAL displacements; other
/// attributes are skipped with a warning, as marq does not draw them).
std::vector<GltfContent::MorphTarget> morphTargets(const tinygltf::Primitive& p,
                                                   std::size_t vertexCount,
                                                   const std::string& label, const Reader& reader,
                                                   const std::filesystem::path& file) {
    std::vector<GltfContent::MorphTarget> targets;
    for (std::size_t t = 0; t < p.targets.size(); ++t) {
        GltfContent::MorphTarget target;
        for (const auto& [attribute, index] : p.targets[t]) {
            const std::string what =
                label + ": morph target " + std::to_string(t) + " " + attribute;
            if (attribute != "POSITION" && attribute != "NORMAL") {
                MARQ_LOG(Warning) << file.string() << ": " << what << " is not used";
                continue;
            }
            const tinygltf::Accessor& a = reader.accessor(index, what.c_str());
            if (a.count != vertexCount) {
                reader.fail(what + ": " + std::to_string(a.count) +
                            " elements, the primitive has " + std::to_string(vertexCount) +
                            " vertices");
            }
            const auto deltas = reader.floats(a, 3, what.c_str());
            auto& out = attribute == "POSITION" ? target.positions : target.normals;
            out.resize(vertexCount);
            for (std::size_t v = 0; v < vertexCount; ++v)
                out[v] = Vec3f(deltas[3 * v], deltas[3 * v + 1], deltas[3 * v + 2]);
        }
        targets.push_back(std::move(target));
    }
    return targets;
}

/// Per-vertex normals from the faces around each vertex, for meshes that
/// come without them.
void computeNormals(Mesh& mesh) {
    std::vector<Vec3f> sums(mesh.vertices.size(), Vec3f::Zero());
    for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const Vec3f& a = mesh.vertices[mesh.indices[i]].position;
        const Vec3f& b = mesh.vertices[mesh.indices[i + 1]].position;
        const Vec3f& c = mesh.vertices[mesh.indices[i + 2]].position;
        const Vec3f n = (b - a).cross(c - a);
        for (int k = 0; k < 3; ++k) sums[mesh.indices[i + k]] += n;
    }
    for (std::size_t v = 0; v < sums.size(); ++v) {
        if (sums[v].norm() > 0) mesh.vertices[v].normal = sums[v].normalized();
    }
}

}  // namespace

std::unique_ptr<GltfContent> GltfContent::load(const std::filesystem::path& file) {
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    ImageLoading loading{&model};
    loader.SetImageLoader(loadImage, &loading);
    std::string err;
    std::string warn;
    const bool binary = file.extension() == ".glb";
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                           : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
    if (!warn.empty()) {
        MARQ_LOG(Warning) << file.string() << ": " << warn;
    }
    if (!ok) {
        // tinygltf ends each of its messages with a newline.
        while (!err.empty() && err.back() == '\n') err.pop_back();
        throw Error::inFile(file, "not a readable glTF 2.0 file: " + err);
    }
    const Reader reader(model, file);
    auto content = std::make_unique<GltfContent>();

    for (const tinygltf::Image& image : model.images)
        content->textures_.push_back(textureFrom(image, reader));
    for (const tinygltf::Material& m : model.materials) {
        GltfMaterial material;
        const auto& pbr = m.pbrMetallicRoughness;
        for (std::size_t c = 0; c < 4 && c < pbr.baseColorFactor.size(); ++c) {
            material.baseColor[static_cast<Eigen::Index>(c)] =
                static_cast<float>(pbr.baseColorFactor[c]);
        }
        const int t = pbr.baseColorTexture.index;
        if (t >= 0 && static_cast<std::size_t>(t) < model.textures.size()) {
            const int source = model.textures[static_cast<std::size_t>(t)].source;
            if (source >= 0 && static_cast<std::size_t>(source) < content->textures_.size()) {
                material.texture = source;
            }
        }
        content->materials_.push_back(material);
    }

    // Per glTF mesh: its morph target count and default weights.
    std::vector<std::vector<float>> meshWeights;
    for (const tinygltf::Mesh& m : model.meshes) {
        const std::string label = meshLabel(content->primitives_.size(), m.name);
        std::vector<Primitive> primitives;
        for (const tinygltf::Primitive& p : m.primitives) {
            if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) {
                reader.fail("mesh \"" + m.name + "\": primitive mode " + std::to_string(p.mode) +
                            " is not supported (triangles only)");
            }
            const auto position = p.attributes.find("POSITION");
            if (position == p.attributes.end())
                reader.fail("mesh \"" + m.name + "\": a primitive has no POSITION");
            const auto positions =
                reader.floats(reader.accessor(position->second, "POSITION"), 3, "POSITION");
            const std::size_t count = positions.size() / 3;
            Mesh mesh;
            mesh.vertices.resize(count);
            for (std::size_t v = 0; v < count; ++v) {
                mesh.vertices[v].position =
                    Vec3f(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
            }
            const auto normal = p.attributes.find("NORMAL");
            if (normal != p.attributes.end()) {
                const auto& a = reader.accessor(normal->second, "NORMAL");
                if (a.count != count)
                    reader.fail("mesh \"" + m.name + "\": NORMAL and POSITION counts differ");
                const auto normals = reader.floats(a, 3, "NORMAL");
                for (std::size_t v = 0; v < count; ++v) {
                    mesh.vertices[v].normal =
                        Vec3f(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
                }
            }
            const auto uv = p.attributes.find("TEXCOORD_0");
            if (uv != p.attributes.end()) {
                const auto& a = reader.accessor(uv->second, "TEXCOORD_0");
                if (a.count != count)
                    reader.fail("mesh \"" + m.name + "\": TEXCOORD_0 and POSITION counts differ");
                const auto uvs = reader.floats(a, 2, "TEXCOORD_0");
                for (std::size_t v = 0; v < count; ++v)
                    mesh.vertices[v].uv = Vec2f(uvs[2 * v], uvs[2 * v + 1]);
            }
            if (p.indices >= 0) {
                mesh.indices = reader.indices(reader.accessor(p.indices, "indices"));
            } else {
                mesh.indices.resize(count);
                for (std::size_t v = 0; v < count; ++v)
                    mesh.indices[v] = static_cast<std::uint32_t>(v);
            }
            if (mesh.indices.size() % 3 != 0)
                reader.fail("mesh \"" + m.name + "\": index count is not a multiple of 3");
            for (const std::uint32_t i : mesh.indices) {
                if (i >= count)
                    reader.fail("mesh \"" + m.name + "\": index " + std::to_string(i) +
                                " past the last vertex");
            }
            if (normal == p.attributes.end()) computeNormals(mesh);
            int material = p.material;
            if (material >= static_cast<int>(content->materials_.size())) material = -1;
            auto targets = morphTargets(p, count, label, reader, file);
            if (!primitives.empty() && targets.size() != primitives.front().targets.size()) {
                reader.fail(label + ": primitive " + std::to_string(primitives.size()) + " has " +
                            std::to_string(targets.size()) + " morph targets but primitive 0 has " +
                            std::to_string(primitives.front().targets.size()) +
                            " (glTF wants the same number in every primitive)");
            }
            content->meshes_.push_back(std::move(mesh));
            primitives.push_back({content->meshes_.size() - 1, material, std::move(targets),
                                  normal == p.attributes.end()});
        }
        const std::size_t targetCount = primitives.empty() ? 0 : primitives.front().targets.size();
        if (!m.weights.empty() && m.weights.size() != targetCount) {
            reader.fail(label + ": " + std::to_string(m.weights.size()) + " weights for " +
                        std::to_string(targetCount) + " morph targets");
        }
        std::vector<float> weights(targetCount, 0.0F);
        for (std::size_t i = 0; i < m.weights.size(); ++i)
            weights[i] = static_cast<float>(m.weights[i]);
        meshWeights.push_back(std::move(weights));
        content->primitives_.push_back(std::move(primitives));
    }

    const int nodeCount = static_cast<int>(model.nodes.size());
    for (const tinygltf::Node& n : model.nodes) {
        GltfNodeData node;
        Trs trs;
        if (n.matrix.size() == 16) {
            Mat4f m;
            for (int i = 0; i < 16; ++i)
                m(i % 4, i / 4) = static_cast<float>(n.matrix[static_cast<std::size_t>(i)]);
            node.matrix = m;
        }
        if (n.translation.size() == 3) {
            trs.translation =
                Vec3f(static_cast<float>(n.translation[0]), static_cast<float>(n.translation[1]),
                      static_cast<float>(n.translation[2]));
        }
        if (n.rotation.size() == 4) {
            trs.rotation =
                Quatf(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                      static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2]))
                    .normalized();
        }
        if (n.scale.size() == 3) {
            trs.scale = Vec3f(static_cast<float>(n.scale[0]), static_cast<float>(n.scale[1]),
                              static_cast<float>(n.scale[2]));
        }
        node.mesh = n.mesh >= 0 && static_cast<std::size_t>(n.mesh) < content->primitives_.size()
                        ? n.mesh
                        : -1;
        if (node.mesh >= 0 && !meshWeights[static_cast<std::size_t>(node.mesh)].empty()) {
            // A morphed mesh: this node's own weights and vertex buffers, so
            // two nodes sharing the mesh can show different shapes.
            const auto& defaults = meshWeights[static_cast<std::size_t>(node.mesh)];
            node.targetCount = defaults.size();
            node.firstWeight = content->restWeights_.size();
            node.firstMorphed = content->morphed_.size();
            if (!n.weights.empty() && n.weights.size() != defaults.size()) {
                reader.fail("node \"" + n.name + "\": " + std::to_string(n.weights.size()) +
                            " weights for the " + std::to_string(defaults.size()) +
                            " morph targets of its " +
                            meshLabel(static_cast<std::size_t>(node.mesh),
                                      model.meshes[static_cast<std::size_t>(node.mesh)].name));
            }
            for (std::size_t i = 0; i < defaults.size(); ++i) {
                content->restWeights_.push_back(
                    n.weights.empty() ? defaults[i] : static_cast<float>(n.weights[i]));
            }
            for (const Primitive& p : content->primitives_[static_cast<std::size_t>(node.mesh)])
                content->morphed_.push_back(content->meshes_[p.mesh]);
        } else if (!n.weights.empty()) {
            reader.fail("node \"" + n.name + "\": has weights but no mesh with morph targets");
        }
        for (const int child : n.children) {
            if (child < 0 || child >= nodeCount)
                reader.fail("node \"" + n.name + "\": child " + std::to_string(child) +
                            " does not exist");
            node.children.push_back(child);
        }
        if (n.skin >= 0) {
            MARQ_LOG(Warning) << file.string() << ": node \"" << n.name
                              << "\": skins are not supported, drawn unskinned";
        }
        content->nodes_.push_back(std::move(node));
        content->restPose_.push_back(trs);
    }
    content->pose_ = content->restPose_;
    content->weights_ = content->restWeights_;
    content->animatedWeights_ = content->restWeights_;
    content->appliedWeights_.assign(content->restWeights_.size(),
                                    std::numeric_limits<float>::quiet_NaN());

    const int sceneIndex = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<std::size_t>(sceneIndex) < model.scenes.size()) {
        for (const int root : model.scenes[static_cast<std::size_t>(sceneIndex)].nodes) {
            if (root < 0 || root >= nodeCount)
                reader.fail("scene: node " + std::to_string(root) + " does not exist");
            content->roots_.push_back(root);
        }
    } else {
        // No scene: every node that is nobody's child is a root.
        std::vector<bool> isChild(model.nodes.size(), false);
        for (const auto& node : content->nodes_) {
            for (const int c : node.children) isChild[static_cast<std::size_t>(c)] = true;
        }
        for (int i = 0; i < nodeCount; ++i) {
            if (!isChild[static_cast<std::size_t>(i)]) content->roots_.push_back(i);
        }
    }
    // A node list that loops back would never finish drawing, and drawing
    // recurses per level: refuse cycles and absurd depths alike.
    constexpr int kMaxDepth = 256;
    const std::function<void(int, int)> visit = [&](int index, int level) {
        if (level > kMaxDepth) {
            reader.fail("the node hierarchy contains a cycle or is deeper than " +
                        std::to_string(kMaxDepth) + " levels");
        }
        for (const int c : content->nodes_[static_cast<std::size_t>(index)].children)
            visit(c, level + 1);
    };
    for (const int root : content->roots_) visit(root, 0);

    for (const tinygltf::Animation& a : model.animations) {
        Animation animation;
        animation.name = a.name;
        for (const tinygltf::AnimationChannel& c : a.channels) {
            if (c.target_node < 0 || c.target_node >= nodeCount)
                reader.fail("animation \"" + a.name + "\": channel targets a missing node");
            if (c.sampler < 0 || static_cast<std::size_t>(c.sampler) >= a.samplers.size()) {
                reader.fail("animation \"" + a.name + "\": channel uses a missing sampler");
            }
            const tinygltf::AnimationSampler& s = a.samplers[static_cast<std::size_t>(c.sampler)];
            Channel channel;
            channel.node = c.target_node;
            int components = 3;
            if (c.target_path == "translation") {
                channel.path = Path::Translation;
            } else if (c.target_path == "rotation") {
                channel.path = Path::Rotation;
                components = 4;
            } else if (c.target_path == "scale") {
                channel.path = Path::Scale;
            } else if (c.target_path == "weights") {
                channel.path = Path::Weights;
                components = 1;
                if (content->nodes_[static_cast<std::size_t>(c.target_node)].targetCount == 0) {
                    reader.fail("animation \"" + a.name + "\": a weights channel targets node " +
                                std::to_string(c.target_node) +
                                ", which has no mesh with morph targets");
                }
            } else {
                reader.fail("animation \"" + a.name + "\": unknown target path \"" + c.target_path +
                            "\"");
            }
            const bool cubic = s.interpolation == "CUBICSPLINE";
            Interpolation interpolation = Interpolation::Linear;
            if (s.interpolation == "STEP") {
                interpolation = Interpolation::Step;
            } else if (cubic) {
                interpolation = Interpolation::CubicSpline;
            } else if (s.interpolation != "LINEAR") {
                reader.fail("animation \"" + a.name + "\": unknown interpolation \"" +
                            s.interpolation + "\"");
            }
            auto times =
                reader.floats(reader.accessor(s.input, "animation input"), 1, "animation input");
            const auto values = reader.floats(reader.accessor(s.output, "animation output"),
                                              components, "animation output");
            // A cubic spline stores in-tangent, value, out-tangent per key.
            const std::size_t perKey = cubic ? 3 : 1;
            const std::size_t keys = times.size();
            if (channel.path == Path::Weights) {
                const std::size_t targets =
                    content->nodes_[static_cast<std::size_t>(c.target_node)].targetCount;
                if (values.size() != keys * perKey * targets) {
                    reader.fail("animation \"" + a.name + "\": weights of node " +
                                std::to_string(c.target_node) + ": " + std::to_string(keys) +
                                " key times of " + std::to_string(targets) + " morph targets" +
                                (cubic ? " (3 numbers each, cubic spline)" : "") + " need " +
                                std::to_string(keys * perKey * targets) +
                                " numbers, the output has " + std::to_string(values.size()));
                }
                channel.weightsTrack.times = std::move(times);
                channel.weightsTrack.values = values;
                channel.weightsTrack.width = targets;
                channel.weightsTrack.interpolation = interpolation;
            } else {
                if (values.size() != keys * perKey * static_cast<std::size_t>(components)) {
                    reader.fail("animation \"" + a.name + "\": " + std::to_string(keys) +
                                " key times but " +
                                std::to_string(values.size() / components / perKey) + " values");
                }
                channel.track.times = std::move(times);
                channel.track.interpolation = interpolation;
                const auto vec4 = [&](std::size_t element) {
                    const float* v = &values[element * components];
                    return Vec4f(v[0], v[1], v[2], components == 4 ? v[3] : 0.0F);
                };
                for (std::size_t k = 0; k < keys; ++k) {
                    channel.track.values.push_back(vec4(k * perKey + (cubic ? 1 : 0)));
                    if (cubic) {
                        channel.track.inTangents.push_back(vec4(k * perKey));
                        channel.track.outTangents.push_back(vec4(k * perKey + 2));
                    }
                }
            }
            try {
                if (channel.path == Path::Weights) {
                    checkTrack(channel.weightsTrack, "animation");
                } else {
                    checkTrack(channel.track, "animation");
                }
            } catch (const Error& e) {
                reader.fail("animation \"" + a.name + "\": " + e.what());
            }
            animation.duration = std::max(animation.duration, channel.path == Path::Weights
                                                                  ? channel.weightsTrack.duration()
                                                                  : channel.track.duration());
            animation.channels.push_back(std::move(channel));
        }
        content->animations_.push_back(std::move(animation));
    }
    MARQ_LOG(Info) << file.string() << ": " << content->meshes_.size() << " primitives, "
                   << content->triangleCount() << " triangles, " << content->textures_.size()
                   << " textures, " << content->animations_.size() << " animations, "
                   << content->morphed_.size() << " morphed meshes";
    return content;
}

}  // namespace marq::gfx::scene
