"""The mesh loaders (xrti/render/mesh.py) on small files the tests write: trimesh's formats with their
scenes flattened, the npm packages' modules, the parse cache, and a clear MeshError for each bad mesh."""
from __future__ import annotations

import base64
import gzip
import json
import struct

import numpy as np
import pytest

from xrti.render import mesh
from xrti.render.scene import build_scene

pytestmark = pytest.mark.needs("host")

TRIANGLE = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def write(path, data):
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    return path


def triangles(m: mesh.Mesh) -> list:
    """The mesh's triangles as sorted corner lists: what a renderer sees, whatever the vertex order."""
    return sorted(sorted(map(tuple, t)) for t in m.vertices[m.faces].tolist())


def test_obj_polygons_and_objects(tmp_path):
    """A quad with normals, and a second object with negative (relative) indices: three triangles in one
    mesh. (trimesh counts negative indices from the file's last vertex, not the face's: see mesh.py.)"""
    text = ("o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n"
            "o other\nv 0 0 2\nv 1 0 2\nv 0 1 2\nf -3 -2 -1\n")
    m = mesh.load(write(tmp_path / "q.obj", text))
    assert triangles(m) == sorted([sorted([(0, 0, 0), (1, 0, 0), (1, 1, 0)]), sorted([(0, 0, 0), (1, 1, 0), (0, 1, 0)]),
                                   sorted([(0, 0, 2), (1, 0, 2), (0, 1, 2)])])


def test_obj_negative_indices_count_back_from_the_face_in_every_object(tmp_path):
    """Two objects, each with relative indices (with texture and normal indices too), and a vertex
    after the last face: each face is the three vertices just before it, as the OBJ format says."""
    text = ("o first\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf -3/-1/-1 -2/-1/-1 -1/-1/-1\n"
            "o second\nv 0 0 5\nv 2 0 5\nv 0 2 5\nvn 0 0 1\nf -3//-1 -2//-2 -1//-1\nv 9 9 9\n")
    m = mesh.load(write(tmp_path / "objects.obj", text))
    assert triangles(m) == sorted([sorted([(0, 0, 0), (1, 0, 0), (0, 1, 0)]), sorted([(0, 0, 5), (2, 0, 5), (0, 2, 5)])])
    assert mesh.absolute_obj_indices(b"v 0 0 0\nf 1 2 3\n") == b"v 0 0 0\nf 1 2 3\n"  # nothing relative: as it was


def binary_ply(order: str) -> bytes:
    header = (f"ply\nformat binary_{'little' if order == '<' else 'big'}_endian 1.0\nelement vertex 3\n"
              "property float x\nproperty float y\nproperty float z\nelement face 1\n"
              "property list uchar int vertex_indices\nend_header\n").encode()
    vertices = struct.pack(order + "9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    return header + vertices + struct.pack(order + "B3i", 3, 0, 1, 2)


@pytest.mark.parametrize("order", "<>")
def test_binary_ply(tmp_path, order):
    m = mesh.load(write(tmp_path / "t.ply", binary_ply(order)))
    assert m.vertices.tolist() == TRIANGLE and m.faces.tolist() == [[0, 1, 2]]


def test_gzipped_ascii_ply(tmp_path):
    text = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    m = mesh.load(write(tmp_path / "t.ply.gz", gzip.compress(text.encode())))
    assert len(m.faces) == 2 and m.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def test_ascii_and_binary_stl(tmp_path):
    ascii_stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
    facet = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    binary_stl = b"\0" * 80 + struct.pack("<I", 1) + facet
    for name, data in (("a.stl", ascii_stl), ("b.stl", binary_stl)):
        assert triangles(mesh.load(write(tmp_path / name, data))) == [sorted(map(tuple, TRIANGLE))]


def test_off(tmp_path):
    m = mesh.load(write(tmp_path / "t.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"))
    assert len(m.faces) == 2 and m.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def gltf_document(buffer_uri: str | None, length: int) -> dict:
    """One triangle mesh used by two nodes, the second moved by +5 in z under a parent scaled by 2."""
    buffer = {"byteLength": length} | ({"uri": buffer_uri} if buffer_uri else {})
    return {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"scale": [2, 2, 2], "children": [2]}, {"mesh": 0, "translation": [0, 0, 5]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [buffer],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
    }


GLTF_BUFFER = struct.pack("<9f3H", 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 2) + b"\0\0"  # padded to 4 bytes
GLTF_TRIANGLES = sorted([sorted(map(tuple, TRIANGLE)), sorted([(0, 0, 10), (2, 0, 10), (0, 2, 10)])])


def test_glb_scene_is_flattened_with_its_transforms(tmp_path):
    document = json.dumps(gltf_document(None, len(GLTF_BUFFER))).encode()
    document += b" " * (-len(document) % 4)
    chunks = struct.pack("<I4s", len(document), b"JSON") + document + struct.pack("<I4s", len(GLTF_BUFFER), b"BIN\0") + GLTF_BUFFER
    glb = struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks
    assert triangles(mesh.load(write(tmp_path / "s.glb", glb))) == GLTF_TRIANGLES


def test_gltf_with_an_embedded_buffer(tmp_path):
    uri = "data:application/octet-stream;base64," + base64.b64encode(GLTF_BUFFER).decode()
    path = write(tmp_path / "s.gltf", json.dumps(gltf_document(uri, len(GLTF_BUFFER))))
    assert triangles(mesh.load(path)) == GLTF_TRIANGLES


def test_npm_module_and_json(tmp_path):
    js = "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];\nexports.cells=[[0,1,2]];\n"
    assert mesh.load(write(tmp_path / "m.js", js)).faces.tolist() == [[0, 1, 2]]
    data = {"positions": TRIANGLE, "cells": [[2, 1, 0]]}
    assert mesh.load(write(tmp_path / "m.json", json.dumps(data))).faces.tolist() == [[2, 1, 0]]


def test_large_meshes_are_parsed_once(tmp_path, monkeypatch):
    monkeypatch.setattr(mesh, "PARSED", tmp_path / "parsed")
    monkeypatch.setattr(mesh, "PARSED_FROM_BYTES", 0)
    path = write(tmp_path / "t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    first = mesh.load(path)
    [cached] = (tmp_path / "parsed").iterdir()
    assert mesh.load(path).vertices.tolist() == first.vertices.tolist() == TRIANGLE
    write(path, "OFF\n3 1 0\n0 0 0\n2 0 0\n0 1 0\n3 0 1 2\n")  # a changed file is parsed again
    assert mesh.load(path).vertices.tolist()[1] == [2, 0, 0]
    assert len(list((tmp_path / "parsed").iterdir())) == 2


BAD_MESHES = [
    ("empty.obj", "", "no triangles"),
    ("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles"),
    ("solid.stl", "solid x\n", "no triangles"),
    ("index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "face index outside"),
    ("index.ply", binary_ply("<")[:-4] + struct.pack("<i", 7), "a face index is outside 0..2"),
    ("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "cannot read it as OBJ"),
    ("nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN"),
    ("inf.off", "OFF\n3 1 0\n0 0 inf\n1 0 0\n0 1 0\n3 0 1 2\n", "NaN or infinite"),
    ("word.obj", "v 0 zero 0\n", "cannot read it as OBJ"),
    ("short.ply", binary_ply("<")[:-6], "cannot read it as PLY"),
    ("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "cannot read it as PLY"),
    ("junk.glb", "glTF but not really", "cannot read it as GLB"),
    ("broken.ply.gz", b"\x1f\x8b\x08\x00garbage", "cannot read it"),
    ("nocells.js", "exports.positions=[[0,0,0]];\n", "'cells'"),
    ("code.js", "exports.positions=make();\nexports.cells=[];\n", "not a literal array"),
    ("mesh.xyz", "0 0 0\n", "unknown mesh format"),
]


@pytest.mark.parametrize("name, content, message", BAD_MESHES, ids=[b[0] for b in BAD_MESHES])
def test_malformed_meshes_raise_a_clear_error(tmp_path, name, content, message):
    with pytest.raises(mesh.MeshError, match=message) as error:
        mesh.load(write(tmp_path / name, content))
    assert str(tmp_path / name) in str(error.value)  # the error names the file


def test_missing_mesh_names_the_fetch_script(tmp_path):
    with pytest.raises(mesh.MeshError, match="fetch-meshes.sh"):
        mesh.load(tmp_path / "absent.obj")


fetched = pytest.mark.skipif(not (mesh.MESHES / mesh.MESH_FILES["bunny"]).exists(), reason="run scripts/fetch-meshes.sh")


@fetched
@pytest.mark.parametrize("name, count", [("bunny", 3674), ("teapot", 992), ("dragon", 11102),
                                         pytest.param("dragon-full", 871414, marks=pytest.mark.slow)])
def test_benchmark_meshes_have_their_published_sizes(name, count):
    """Triangle counts from docs/robustness.md §4 (the full dragon: its PLY header)."""
    m = mesh.scene_mesh(name)
    assert len(m.faces) == count
    light = build_scene(name, 4, 4).header["light"][0]
    assert light[1] > m.vertices[:, 1].max()  # shadow rays rely on it (raytracer.c shadowed())
