"""The double-precision reference render, in C (prep/reference.c): the ray tracer's camera and shading,
every ray against the triangles in float64 (Moller-Trumbore without tolerances), through the scene
image's own BVH."""
from __future__ import annotations

import numpy as np

from xrti.render import native
from xrti.render.scene import Scene


def view_of(scene: Scene) -> native.View:
    """The scene header's camera, light and shading constants, in double."""
    h = scene.header[0]
    view = native.View()
    for name in ("eye", "corner", "du", "dv", "light", "background"):
        getattr(view, name)[:] = [float(x) for x in h[name]]
    view.ambient, view.shadow_bias = float(h["ambient"]), float(h["shadow_bias"])
    view.width, view.height = scene.size
    return view


def reference_render(scene: Scene, rows: tuple[int, int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The frame (or its rows first..last-1) in float64 with the ray tracer's shading:
    (rgb (h, w, 3) uint8, hit (h, w) int64 triangle index, -1 for a miss)."""
    width, height = scene.size
    first, last = rows or (0, height)
    if not 0 <= first < last <= height:
        raise ValueError(f"rows {first}..{last} are not inside the frame's 0..{height}")
    nodes = native.c_array(scene.nodes, native.NODE)
    triangles = native.c_array(scene.triangles, np.float32)
    normals = native.c_array(scene.normals, np.float32)
    albedo = native.c_array(scene.albedo, np.float32)
    rgb = np.empty((last - first, width, 3), np.uint8)
    hit = np.empty((last - first, width), np.int64)
    status = native.lib().prep_reference_render(view_of(scene), nodes.ctypes.data, len(nodes), triangles.ctypes.data,
                                                normals.ctypes.data, albedo.ctypes.data, len(triangles), first, last,
                                                rgb.ctypes.data, hit.ctypes.data)
    if status == native.BAD_BVH:
        raise ValueError(f"the scene's {len(nodes)} BVH nodes are not a tree over its {len(triangles)} triangles")
    if status != 0:
        raise MemoryError(f"no memory for the reference render of {len(triangles)} triangles")
    return rgb, hit
