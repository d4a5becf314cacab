// Scene files (gfx/scene/scene_file.cpp, docs/scene.md): XML nodes, fields,
// USE and connections; the part after the first "\n--\n" line is the glTF
// file a `Gltf` node may name as "content.gltf".
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/gfx/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto [xml, gltf] = marq::fuzz::splitInput(marq::fuzz::asText(data, size));
    marq::fuzz::writeFile("content.gltf", gltf);
    marq::gfx::scene::SceneContext context;
    context.width = 64;
    context.height = 48;
    try {
        (void)marq::gfx::scene::loadSceneText(xml, marq::fuzz::scratchDirectory() / "scene.xml",
                                              context);
    } catch (const marq::Error&) {
    }
    return 0;
}
