#!/usr/bin/env python3
"""Writes box.gltf: the glTF 2.0 test content of tests/gfx/test_scene*.cpp.

A textured unit cube (24 vertices with normals and UVs, 36 uint16 indices, a
4x4 RGBA PNG: red, green, blue and white quadrants) under a parent node
"pivot", and two animations: "spin" (pivot translation linear over keys 0, 1,
2 s; pivot rotation 0 -> 90 degrees about y, linear = slerp; box scale step
1 -> 2 at 1 s) and "bounce" (box translation 0 -> 1 in y over 1 s). Every
buffer is embedded as base64, so the file stands alone (about 3 KB).
"""
import base64
import json
import math
import struct
import zlib


def png_rgba(width, height, pixels):
    raw = b"".join(b"\x00" + bytes(sum((list(p) for p in row), [])) for row in pixels)

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def cube():
    # (normal, right, up) per face; corners listed counter-clockwise from outside.
    faces = [((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
             ((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1))]
    positions, normals, uvs, indices = [], [], [], []
    for n, r, u in faces:
        base = len(positions)
        for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            positions.append(tuple(0.5 * n[i] + 0.5 * s * r[i] + 0.5 * t * u[i] for i in range(3)))
            normals.append(n)
            uvs.append(((s + 1) / 2, (1 - t) / 2))  # v runs down the image
        indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return positions, normals, uvs, indices


def main():
    positions, normals, uvs, indices = cube()
    s45 = math.sin(math.pi / 4)
    blobs = [
        ("positions", b"".join(struct.pack("<3f", *p) for p in positions)),
        ("normals", b"".join(struct.pack("<3f", *n) for n in normals)),
        ("uvs", b"".join(struct.pack("<2f", *t) for t in uvs)),
        ("indices", struct.pack("<36H", *indices)),
        ("t3", struct.pack("<3f", 0, 1, 2)),
        ("translations", struct.pack("<9f", 0, 0, 0, 1, 0, 0, 1, 2, 0)),
        ("t2", struct.pack("<2f", 0, 2)),
        ("rotations", struct.pack("<8f", 0, 0, 0, 1, 0, s45, 0, s45)),
        ("t01", struct.pack("<2f", 0, 1)),
        ("scales", struct.pack("<6f", 1, 1, 1, 2, 2, 2)),
        ("bounce", struct.pack("<6f", 0, 0, 0, 0, 1, 0)),
    ]
    buffer, views = b"", {}
    for name, blob in blobs:
        views[name] = (len(buffer), len(blob))
        buffer += blob + b"\x00" * (-len(blob) % 4)
    order = [name for name, _ in blobs]
    accessors = []

    def accessor(view, count, kind, component=5126, **extra):
        accessors.append(dict(bufferView=order.index(view), componentType=component, count=count,
                              type=kind, **extra))
        return len(accessors) - 1

    lo = [min(p[i] for p in positions) for i in range(3)]
    hi = [max(p[i] for p in positions) for i in range(3)]
    a_pos = accessor("positions", 24, "VEC3", min=lo, max=hi)
    a_nrm = accessor("normals", 24, "VEC3")
    a_uv = accessor("uvs", 24, "VEC2")
    a_idx = accessor("indices", 36, "SCALAR", component=5123)
    a_t3 = accessor("t3", 3, "SCALAR", min=[0], max=[2])
    a_tr = accessor("translations", 3, "VEC3")
    a_t2 = accessor("t2", 2, "SCALAR", min=[0], max=[2])
    a_rot = accessor("rotations", 2, "VEC4")
    a_t01 = accessor("t01", 2, "SCALAR", min=[0], max=[1])
    a_sc = accessor("scales", 2, "VEC3")
    a_bounce = accessor("bounce", 2, "VEC3")

    q = (255, 255, 255, 255)
    red, green, blue = (255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255)
    pixels = [[red, red, green, green], [red, red, green, green],
              [blue, blue, q, q], [blue, blue, q, q]]
    gltf = {
        "asset": {"version": "2.0", "generator": "marq tests/data/scenes/make_box_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "pivot", "children": [1], "translation": [0, 0, 0]},
                  {"name": "box", "mesh": 0}],
        "meshes": [{"name": "box", "primitives": [{
            "attributes": {"POSITION": a_pos, "NORMAL": a_nrm, "TEXCOORD_0": a_uv},
            "indices": a_idx, "material": 0}]}],
        "materials": [{"name": "quadrants", "pbrMetallicRoughness": {
            "baseColorFactor": [1, 1, 1, 1], "baseColorTexture": {"index": 0}}}],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "images": [{"uri": "data:image/png;base64," + base64.b64encode(png_rgba(4, 4, pixels)).decode()}],
        "animations": [
            {"name": "spin",
             "samplers": [{"input": a_t3, "output": a_tr, "interpolation": "LINEAR"},
                          {"input": a_t2, "output": a_rot, "interpolation": "LINEAR"},
                          {"input": a_t01, "output": a_sc, "interpolation": "STEP"}],
             "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
                          {"sampler": 1, "target": {"node": 0, "path": "rotation"}},
                          {"sampler": 2, "target": {"node": 1, "path": "scale"}}]},
            {"name": "bounce",
             "samplers": [{"input": a_t01, "output": a_bounce}],
             "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]}],
        "buffers": [{"byteLength": len(buffer),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buffer).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": views[n][0], "byteLength": views[n][1]} for n in order],
        "accessors": accessors,
    }
    with open("box.gltf", "w") as out:
        json.dump(gltf, out, separators=(",", ":"))
        out.write("\n")


if __name__ == "__main__":
    main()
