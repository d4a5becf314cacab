// glTF 2.0 in JSON (gfx/scene/gltf_loader.cpp through tinygltf): meshes, accessors, morph targets,
// animations; buffers embedded as data: URIs.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "scene/gltf_content.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("model.gltf", marq::fuzz::asText(data, size));
    try {
        (void)marq::gfx::scene::GltfContent::load(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
