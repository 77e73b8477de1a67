"""An interactive 3D view of a scene (model/scene.py) in ONE self-contained HTML file that opens
offline: no request leaves the page (checked in headless Chromium, tests/test_scene3d.py).

Viewer: viser (the ``view`` extra). Its wheel ships the whole web client as one HTML file (the
three.js viewer compressed inside it, with the one environment map it lights by), and
``StateSerializer.as_html()`` writes a recorded scene into a copy of it (zstd-compressed msgpack,
base64, read by the client from ``window.__VISER_EMBED_DATA__``). Compared, 2026-12, on the G1 at
2,000 triangles a link (72,000 in all): viser 1.1.1 writes 1.7 MB; meshcat 0.3.2's static export
(its viewer inlined) 2.7 MB, from a release of 2021, and only through a ZeroMQ server process it
spawns (ports 6000 and 7000), with no text labels; plotly 7.2's ``write_html`` 7.0 MB (4.8 MB of
it plotly.js, again in every file), no server, but flat lighting, no shadows and translucent
meshes that sort badly. All three opened offline in Chromium. viser is kept: maintained, the
smallest file, shadows, labels, and a documented export. Its cost: the recording is made by a
``ViserServer``, which serves a websocket while the scene is built; here it binds 127.0.0.1 on a
free port and is stopped before returning (its console banner is swallowed).

Drawn: each body as a mesh (plotting/meshes.py: a URDF mesh decimated to ``max_faces`` triangles,
primitives tessellated) at its T_world_shape, in the scene's colours; boxes translucent; the ground
as a 10 cm grid on z = ground_z_m; each marked pair a red segment with a dot at each end, and its
number and text in a label set off sideways (away from the robot's mid-plane y = 0, stacked in z) on a
leader line; the camera starts at the stills' three-quarter view. An overlay (plain HTML, fixed in
the page's corner) names the scene, the colour key and the pairs.
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import re
import socket
from pathlib import Path

import numpy as np

from ..model.scene import COLORS
from .meshes import box_corners, scene_bounds, shape_triangles
from .scene3d import VIEWS

MAX_FACES = 2000  # triangles a link in the page, as in the stills: G1 1.7 MB (4,000: 2.3 MB; reports/bench/views3d.md)
PAIR_RGB = (214, 39, 40)
BOX_OPACITY = 0.3
LABEL_OFFSET_M = 0.30  # sideways from a pair's midpoint to its label
LABEL_STEP_M = 0.07  # between stacked labels
CAMERA_FOV_RAD = np.radians(45.0)
EMBED = re.compile(r'window\.__VISER_EMBED_DATA__="([A-Za-z0-9+/=]*)"')


def available() -> bool:
    """Whether viser (the ``view`` extra) is installed."""
    import importlib.util

    return importlib.util.find_spec("viser") is not None


def _rgb255(rgb) -> tuple:
    return tuple(int(round(255 * float(c))) for c in rgb)


def _wxyz(R) -> tuple:
    """The unit quaternion (w, x, y, z) of a rotation matrix (viser's orientation)."""
    from trimesh.transformations import quaternion_from_matrix

    T = np.eye(4)
    T[:3, :3] = R
    return tuple(float(v) for v in quaternion_from_matrix(T))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _add_bodies(api, scene, max_faces: int) -> None:
    for k, body in enumerate(scene.bodies):
        V, F = shape_triangles(body.shape, max_faces)
        T = body.T_world_shape
        api.add_mesh_simple(f"/robot/{k:03d}_{body.link}", np.asarray(V, np.float32), np.asarray(F, np.uint32),
                            color=_rgb255(body.color), side="double", wxyz=_wxyz(T[:3, :3]),
                            position=tuple(float(v) for v in T[:3, 3]))


def _add_environment(api, scene, lo, hi) -> None:
    for k, box in enumerate(scene.boxes):
        T = np.asarray(box.T_world_box)
        api.add_box(f"/environment/box_{k}", dimensions=tuple(float(v) for v in box.size_m), color=_rgb255(box.color),
                    opacity=BOX_OPACITY, wxyz=_wxyz(T[:3, :3]), position=tuple(float(v) for v in T[:3, 3]),
                    cast_shadow=False)
        C = box_corners(box.size_m, T)
        edges = np.array([(C[i], C[j]) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1])
        api.add_line_segments(f"/environment/box_{k}_edges", edges.astype(np.float32), colors=_rgb255(box.color),
                              thickness=1.5, thickness_units="screen")
    if scene.ground_z_m is not None:
        size = np.ceil((hi[:2] - lo[:2] + 1.0) / 0.5) * 0.5  # 0.5 m beyond the scene each side, in 0.5 m steps
        centre = 0.5 * (lo[:2] + hi[:2])
        api.add_grid("/environment/ground", width=float(size[0]), height=float(size[1]), cell_size=0.1,
                     section_size=0.5, plane_color=(235, 235, 232), plane_opacity=1.0, shadow_opacity=0.3,
                     position=(float(centre[0]), float(centre[1]), float(scene.ground_z_m)))


def _add_pairs(api, scene) -> None:
    if not scene.pairs:
        return
    P = np.array([[p.p_a_world_m, p.p_b_world_m] for p in scene.pairs], float)
    api.add_line_segments("/pairs/segments", P.astype(np.float32), colors=PAIR_RGB, thickness=4.0,
                          thickness_units="screen")
    stack = {1.0: 0, -1.0: 0}
    leaders = []
    for k, pair in enumerate(scene.pairs, start=1):
        for end, p in (("a", pair.p_a_world_m), ("b", pair.p_b_world_m)):
            api.add_icosphere(f"/pairs/{k}_{end}", radius=0.006, color=PAIR_RGB, position=tuple(float(v) for v in p),
                              cast_shadow=False)
        mid = P[k - 1].mean(axis=0)
        side = 1.0 if mid[1] >= 0 else -1.0
        at = mid + np.array([0.0, side * LABEL_OFFSET_M, LABEL_STEP_M * stack[side]])
        stack[side] += 1
        leaders.append((mid, at))
        api.add_label(f"/pairs/{k}_label", f"{k}  {pair.text}", position=tuple(float(v) for v in at),
                      anchor="center-left" if side > 0 else "center-right")
    api.add_line_segments("/pairs/leaders", np.array(leaders, np.float32), colors=PAIR_RGB, thickness=1.0,
                          thickness_units="screen")


def _camera(server, lo, hi) -> None:
    centre = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    distance = 1.15 * radius / np.tan(0.5 * CAMERA_FOV_RAD)
    server.initial_camera.fov = float(CAMERA_FOV_RAD)
    server.initial_camera.look_at = tuple(float(v) for v in centre)
    server.initial_camera.position = tuple(float(v) for v in centre + distance * VIEWS["three_quarter"].camera_dir)
    server.initial_camera.up = (0.0, 0.0, 1.0)


def _overlay(scene) -> str:
    """The page's key: a fixed box with the name, the colours, the pairs and how to move the view."""
    sides = [s for s in ("left", "right", "trunk") if any(b.side == s for b in scene.bodies)]
    names = {"left": "left limbs", "right": "right limbs", "trunk": "trunk"}
    swatch = '<span style="display:inline-block;width:10px;height:10px;margin:0 4px 0 10px;background:rgb{}"></span>{}'
    items = [swatch.format(_rgb255(COLORS[s]), names[s]) for s in sides]
    items += [swatch.format(_rgb255(b.color), html.escape(b.name)) for b in scene.boxes]
    pairs = "".join(f"<div>{k}&nbsp;&nbsp;{html.escape(p.text)}</div>" for k, p in enumerate(scene.pairs, start=1))
    return ('<div id="posture-opt-key" style="position:fixed;left:12px;bottom:12px;z-index:1000;padding:8px 10px;'
            'background:rgba(255,255,255,0.88);border:1px solid #ccc;border-radius:4px;font:12px sans-serif;'
            f'color:#222;max-width:46em"><b>{html.escape(scene.name)}</b> ({html.escape(scene.geometry)} geometry)'
            f'<div style="margin:4px 0 0 -10px">{"".join(items)}</div>'
            + (f'<div style="margin-top:4px;color:rgb{PAIR_RGB};font-family:monospace">{pairs}</div>' if pairs else "")
            + '<div style="margin-top:4px;color:#666">drag: orbit, right-drag: pan, scroll: zoom; ground grid 10 cm'
            '</div></div>')


def scene_html(scene, *, max_faces: int = MAX_FACES) -> str:
    """The self-contained HTML page of the scene (module docstring)."""
    import viser

    lo, hi = scene_bounds(scene, max_faces)
    if scene.ground_z_m is not None:
        lo[2] = min(lo[2], scene.ground_z_m)
    quiet = io.StringIO()
    with contextlib.redirect_stdout(quiet):
        server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
        try:
            server.scene.set_up_direction("+z")
            _add_bodies(server.scene, scene, max_faces)
            _add_environment(server.scene, scene, lo, hi)
            _add_pairs(server.scene, scene)
            _camera(server, lo, hi)
            page = server.get_scene_serializer().as_html()
        finally:
            server.stop()
    head = page.index("</body>")
    return page[:head] + _overlay(scene) + page[head:]


def write_html(scene, path, *, max_faces: int = MAX_FACES) -> Path:
    """Write scene_html(scene) to ``path`` (its folder created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(scene_html(scene, max_faces=max_faces), encoding="utf-8")
    return path


def embedded_messages(page: str) -> list:
    """The scene messages recorded in a page of scene_html, decoded as viser's client decodes them:

        base64 -> [8 bytes: inner size][zstd frame] -> inner
        inner  =  [8 bytes: n][msgpack, n bytes][binary buffers, each padded to an 8-byte offset]

    Returns the messages as dicts ({"type": "MeshMessage", "name": ..., "props": {...}}), every
    binary placeholder ({"__binary_index": i, "dtype": ...}) replaced by its flat numpy array."""
    import msgspec
    import zstandard

    match = EMBED.search(page)
    if match is None:
        raise ValueError("no embedded viser scene in this page")
    blob = base64.b64decode(match.group(1))
    inner_size = int.from_bytes(blob[:8], "little")
    inner = zstandard.ZstdDecompressor().decompress(blob[8:], max_output_size=inner_size)
    n = int.from_bytes(inner[:8], "little")
    payload = msgspec.msgpack.decode(inner[8:8 + n])
    buffers, offset = [], 8 + n
    for length in payload["binaryBufferLengths"]:
        offset += (8 - offset % 8) % 8
        buffers.append(inner[offset:offset + length])
        offset += length

    def resolve(node):
        if isinstance(node, dict):
            if "__binary_index" in node:
                return np.frombuffer(buffers[node["__binary_index"]], dtype=np.dtype(node["dtype"]))
            return {k: resolve(v) for k, v in node.items()}
        if isinstance(node, list):
            return [resolve(v) for v in node]
        return node

    return [resolve(message) for _t, message in payload["messages"]]


__all__ = ["scene_html", "write_html", "embedded_messages", "available", "MAX_FACES"]
