#!/usr/bin/env python3
"""Writes morph.gltf and the bad_morph_*.gltf files of tests/gfx/test_morph.cpp.

morph.gltf: mesh "blob" with two primitives that share two morph targets:
  - a unit cube (24 vertices, normals, 36 uint16 indices, orange material).
    Target 0 "pull" moves the +z face's 4 corners by +0.5 in z and tilts
    their normals by (0, 0.5, 0); target 1 "squash" moves the +y face's 4
    corners by -0.25 in y (no normal deltas).
  - a tetrahedron without NORMAL (normals come from the faces; blue).
    Target 0 moves its apex (vertex 3) by +0.5 in y, target 1 by +0.5 in x.
  Mesh weights [0, 0]. Node 0 "sheet" uses the mesh with those weights; node
  1 "twin" uses it too, 2 units along x, with node weights [0.25, 0.75].
  Animations on node 0's weights, keys hand-checked in the test:
  - "linear": t 0, 1, 2 -> [0, 0], [1, 0], [0, 1]
  - "step": the same keys, STEP
  - "cubic": CUBICSPLINE, t 0, 2; key 0: in [0, 0], value [0, 0], out [2, 0];
    key 1: in [0, 1], value [1, 0.5], out [0, 0]
  - "pulse": LINEAR t 0, 0.5, 1 -> [0, 0], [1, 1], [0, 0] (the golden test)
Each bad_morph_<case>.gltf breaks one rule (see BAD below). Buffers are
embedded as base64: every file stands alone (a few KB).
"""
import base64
import copy
import json
import struct


def cube():
    faces = [((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
             ((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1))]
    positions, normals, indices = [], [], []
    for n, r, u in faces:
        base = len(positions)
        for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            positions.append(tuple(0.5 * n[i] + 0.5 * s * r[i] + 0.5 * t * u[i] for i in range(3)))
            normals.append(n)
        indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return positions, normals, indices


def build():
    positions, normals, indices = cube()
    pull_pos = [(0, 0, 0.5) if p[2] == 0.5 and n == (0, 0, 1) else (0, 0, 0)
                for p, n in zip(positions, normals)]
    pull_nrm = [(0, 0.5, 0) if n == (0, 0, 1) else (0, 0, 0) for n in normals]
    squash_pos = [(0, -0.25, 0) if n == (0, 1, 0) else (0, 0, 0) for n in normals]
    tetra = [(-0.5, -0.4, 0.3), (0.5, -0.4, 0.3), (0.0, -0.4, -0.5), (0.0, 0.5, 0.0)]
    tetra_idx = [0, 1, 3, 1, 2, 3, 2, 0, 3, 0, 2, 1]
    apex_up = [(0, 0, 0)] * 3 + [(0, 0.5, 0)]
    apex_side = [(0, 0, 0)] * 3 + [(0.5, 0, 0)]

    def vec3s(points):
        return b"".join(struct.pack("<3f", *p) for p in points)

    def floats(values):
        return struct.pack("<%df" % len(values), *values)

    blobs = [
        ("positions", vec3s(positions)), ("normals", vec3s(normals)),
        ("indices", struct.pack("<36H", *indices)),
        ("pull_pos", vec3s(pull_pos)), ("pull_nrm", vec3s(pull_nrm)),
        ("squash_pos", vec3s(squash_pos)),
        ("tetra", vec3s(tetra)), ("tetra_idx", struct.pack("<12H", *tetra_idx)),
        ("apex_up", vec3s(apex_up)), ("apex_side", vec3s(apex_side)),
        ("t012", floats([0, 1, 2])), ("w_linear", floats([0, 0, 1, 0, 0, 1])),
        ("t02", floats([0, 2])), ("w_cubic", floats([0, 0, 0, 0, 2, 0, 0, 1, 1, 0.5, 0, 0])),
        ("t_pulse", floats([0, 0.5, 1])), ("w_pulse", floats([0, 0, 1, 1, 0, 0])),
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

    def bounds(points):
        return dict(min=[min(p[i] for p in points) for i in range(3)],
                    max=[max(p[i] for p in points) for i in range(3)])

    a = dict(
        pos=accessor("positions", 24, "VEC3", **bounds(positions)),
        nrm=accessor("normals", 24, "VEC3"),
        idx=accessor("indices", 36, "SCALAR", component=5123),
        pull_pos=accessor("pull_pos", 24, "VEC3", **bounds(pull_pos)),
        pull_nrm=accessor("pull_nrm", 24, "VEC3"),
        squash_pos=accessor("squash_pos", 24, "VEC3", **bounds(squash_pos)),
        tetra=accessor("tetra", 4, "VEC3", **bounds(tetra)),
        tetra_idx=accessor("tetra_idx", 12, "SCALAR", component=5123),
        apex_up=accessor("apex_up", 4, "VEC3", **bounds(apex_up)),
        apex_side=accessor("apex_side", 4, "VEC3", **bounds(apex_side)),
        t012=accessor("t012", 3, "SCALAR", min=[0], max=[2]),
        w_linear=accessor("w_linear", 6, "SCALAR"),
        t02=accessor("t02", 2, "SCALAR", min=[0], max=[2]),
        w_cubic=accessor("w_cubic", 12, "SCALAR"),
        t_pulse=accessor("t_pulse", 3, "SCALAR", min=[0], max=[1]),
        w_pulse=accessor("w_pulse", 6, "SCALAR"),
    )

    def weights_animation(name, time, values, interpolation):
        return {"name": name,
                "samplers": [{"input": a[time], "output": a[values], "interpolation": interpolation}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}

    gltf = {
        "asset": {"version": "2.0", "generator": "marq tests/data/scenes/make_morph_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "sheet", "mesh": 0},
                  {"name": "twin", "mesh": 0, "translation": [2, 0, 0], "weights": [0.25, 0.75]}],
        "meshes": [{"name": "blob", "weights": [0, 0], "primitives": [
            {"attributes": {"POSITION": a["pos"], "NORMAL": a["nrm"]}, "indices": a["idx"],
             "material": 0,
             "targets": [{"POSITION": a["pull_pos"], "NORMAL": a["pull_nrm"]},
                         {"POSITION": a["squash_pos"]}]},
            {"attributes": {"POSITION": a["tetra"]}, "indices": a["tetra_idx"], "material": 1,
             "targets": [{"POSITION": a["apex_up"]}, {"POSITION": a["apex_side"]}]}],
            "extras": {"targetNames": ["pull", "squash"]}}],
        "materials": [{"name": "orange", "pbrMetallicRoughness": {"baseColorFactor": [1, 0.55, 0.1, 1]}},
                      {"name": "blue", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 1, 1]}}],
        "animations": [weights_animation("linear", "t012", "w_linear", "LINEAR"),
                       weights_animation("step", "t012", "w_linear", "STEP"),
                       weights_animation("cubic", "t02", "w_cubic", "CUBICSPLINE"),
                       weights_animation("pulse", "t_pulse", "w_pulse", "LINEAR")],
        "buffers": [{"byteLength": len(buffer),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buffer).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": views[n][0], "byteLength": views[n][1]} for n in order],
        "accessors": accessors,
    }
    return gltf, a


def bad_cases(good, a):
    """One broken rule per file: name -> the modified glTF."""
    cases = {}

    def case(name, edit):
        g = copy.deepcopy(good)
        edit(g)
        cases[name] = g

    def one_target(g):  # primitive 1 keeps one target, primitive 0 has two
        g["meshes"][0]["primitives"][1]["targets"].pop()
    case("target_count", one_target)

    def short_target(g):  # a cube target that covers only the tetrahedron's 4 vertices
        g["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] = a["apex_up"]
    case("accessor_size", short_target)

    def vec2_target(g):
        g["accessors"][a["squash_pos"]]["type"] = "VEC2"
    case("accessor_type", vec2_target)

    def mesh_weights(g):
        g["meshes"][0]["weights"] = [0, 0, 0]
    case("mesh_weights", mesh_weights)

    def node_weights(g):
        g["nodes"][1]["weights"] = [1]
    case("node_weights", node_weights)

    def output_size(g):  # linear keys with the cubic spline's 12 numbers
        g["animations"][0]["samplers"][0]["output"] = a["w_cubic"]
    case("animation_output", output_size)

    def no_morph_node(g):
        g["nodes"].append({"name": "empty"})
        g["animations"][0]["channels"][0]["target"]["node"] = 2
    case("channel_node", no_morph_node)

    def reads_past(g):  # a target accessor larger than its buffer view
        g["bufferViews"][a["squash_pos"]]["byteLength"] = 24
    case("buffer_view", reads_past)
    return cases


def main():
    good, a = build()
    files = {"morph.gltf": good}
    files.update({"bad_morph_%s.gltf" % k: v for k, v in bad_cases(good, a).items()})
    for name, gltf in files.items():
        with open(name, "w") as out:
            json.dump(gltf, out, separators=(",", ":"))
            out.write("\n")


if __name__ == "__main__":
    main()
