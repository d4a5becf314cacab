#pragma once
/// \file
/// Scene files (docs/scene.md): XML, one element per node and one attribute
/// per field, read in two passes as StbSG does — first every node, then the
/// references between them (USE and Connect), so either may name a node
/// defined further down. Every error names the file, the line and what was
/// expected: unknown node, unknown field, bad field value, a USE or
/// connection naming nothing, a glTF file that is missing or broken.

#include <filesystem>
#include <memory>
#include <string_view>

#include "marq/gfx/scene_graph.h"

namespace marq::gfx::scene {

/// Loads and prepares the scene (glTF content is loaded, relative paths
/// resolved against the file's folder). Throws marq::Error
/// ("FILE:LINE: reason").
std::unique_ptr<Scene> loadSceneFile(const std::filesystem::path& file,
                                     const SceneContext& context);

/// The same for a document in memory; `file` names it in errors and is
/// where relative paths are resolved from.
std::unique_ptr<Scene> loadSceneText(std::string_view xml, const std::filesystem::path& file,
                                     const SceneContext& context);

}  // namespace marq::gfx::scene
