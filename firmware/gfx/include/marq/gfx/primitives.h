#pragma once
/// \file
/// Built-in meshes and textures: the marker cube, benchmark models, and the
/// fallbacks of scene files.

#include "marq/gfx/draw_list.h"

namespace marq::gfx {

/// A unit cube centred on the origin: 24 vertices (flat normals per face),
/// 12 triangles, each face mapping the whole texture.
Mesh unitCube();

/// A unit-radius sphere of `slices` x `stacks` quads (2 * slices * (stacks -
/// 1) triangles), texture u around, v from the north pole.
Mesh uvSphere(int slices, int stacks);

/// An 8x8 checkerboard, white and light grey, size x size texels, opaque.
Texture checkerTexture(int size);

}  // namespace marq::gfx
