// Built without tinygltf (MARQ_WITH_GLTF=OFF): a scene with a Gltf node
// says why it cannot be loaded.
#include "marq/base/error.h"
#include "scene/gltf_content.h"

namespace marq::gfx::scene {

std::unique_ptr<GltfContent> GltfContent::load(const std::filesystem::path& file) {
    throw Error::inFile(file,
                        "this build has no glTF support (configured without MARQ_WITH_GLTF: "
                        "install libtinygltf-dev)");
}

}  // namespace marq::gfx::scene
