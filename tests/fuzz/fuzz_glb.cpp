// Binary glTF 2.0 (.glb, gfx/scene/gltf_loader.cpp through tinygltf): the header, the JSON and BIN
// chunks.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "scene/gltf_content.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto file = marq::fuzz::writeFile("model.glb", marq::fuzz::asText(data, size));
    try {
        (void)marq::gfx::scene::GltfContent::load(file);
    } catch (const marq::Error&) {
    }
    return 0;
}
