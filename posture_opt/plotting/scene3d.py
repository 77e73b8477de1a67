"""Still 3D views of a scene (model/scene.py): front, side and three-quarter, PNG.

Renderer: matplotlib's mplot3d, one ``Poly3DCollection`` holding every triangle of the scene (the
robot's links, the boxes' faces and the ground's tiles), drawn back to front by each triangle's
mean depth (the painter's algorithm), in orthographic projection with equal scaling on the three
axes. Chosen over an OpenGL offscreen renderer (pyrender, pyvista/VTK, open3d) because it needs no
GL library and no GPU (those need EGL or OSMesa from the system), it is already a dependency, and
its PNGs are the same bytes on every run (plotting/save.py). Its limit: triangles that cross are
not split, so where two meshes interpenetrate the nearer triangle wins as a whole; at 2,000
triangles per link (plotting/meshes.py) this shows only as a ragged seam.

Shading (flat, two-sided, per view): a face of unit normal n gets its colour times
``AMBIENT + (1 - AMBIENT) |n . l|`` with l the light direction, from above the camera and over its
left shoulder, so the faces turned to the viewer are brightest. Colours: the robot's left limbs
blue, right limbs orange, the trunk grey (model/scene.py), boxes translucent, the ground a 10 cm
checkerboard (its scale). Marked pairs: a red line between the two points with a dot at each,
drawn over the triangles (so a pair inside a body still shows), and its number in a circle in a
column beside the robot on a leader line to its midpoint (``callouts``); the numbered texts
(label and signed distance) under the colour key.

Views (camera direction from the scene: elevation above the x-y plane, azimuth from +x towards +y):

    front          from +x, 5 deg above: the robot's left on the image's right, z up
    side           from -y (the robot's right side), 5 deg above: x to the right, as the 2D side view
    three_quarter  from the front right, 55 deg round from +x and 20 deg above
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..model.scene import COLORS
from .meshes import MAX_FACES, box_corners, scene_bounds, world_triangles
from .save import write_png

AMBIENT = 0.40
BOX_ALPHA = 0.16
PAIR_COLOR = "#d62728"
CALLOUT_GAP = 0.07
GROUND_TILE_M = 0.10
GROUND_MARGIN_M = 0.25
GROUND_COLORS = ((0.86, 0.86, 0.84), (0.78, 0.78, 0.76))
ZOOM = 1.5  # the cube of equal scaling fills the panel (mplot3d fits its projected corners)
BOX_TILES = 4  # each box face in 4 x 4 tiles: a translucent face sorts with the links around it


@dataclass(frozen=True)
class View:
    name: str
    elev_deg: float
    azim_deg: float
    title: str

    @property
    def camera_dir(self) -> np.ndarray:
        """Unit vector from the scene towards the camera (world)."""
        e, a = np.radians(self.elev_deg), np.radians(self.azim_deg)
        return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


VIEWS = {v.name: v for v in (View("front", 5.0, 0.0, "front (from +x)"),
                             View("side", 5.0, -90.0, "side (from the robot's right, -y)"),
                             View("three_quarter", 20.0, -55.0, "three-quarter (front right, above)"))}


def light_dir(view: View) -> np.ndarray:
    """The light's unit direction: the camera direction tilted up and to the camera's left."""
    c = view.camera_dir
    up = np.array([0.0, 0.0, 1.0])
    left = np.cross(c, up)
    left = left / (np.linalg.norm(left) or 1.0)
    l_dir = c + 0.7 * up + 0.5 * left
    return l_dir / np.linalg.norm(l_dir)


def shade(polys: np.ndarray, rgb: np.ndarray, view: View) -> np.ndarray:
    """(m, 3) shaded RGB of flat polygons (m, k, 3) (normal from their first three vertices) with
    base colours rgb (m, 3)."""
    n = np.cross(polys[:, 1] - polys[:, 0], polys[:, 2] - polys[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    k = AMBIENT + (1 - AMBIENT) * np.abs(n @ light_dir(view))
    return np.clip(rgb * k[:, None], 0, 1)


def _quad_tiles(corner, du, dv, n_u: int, n_v: int) -> np.ndarray:
    """(n_u n_v, 4, 3) quads tiling the parallelogram corner + s du + t dv, s, t in [0, 1]."""
    out = []
    for i in range(n_u):
        for j in range(n_v):
            a = corner + (i / n_u) * du + (j / n_v) * dv
            out.append((a, a + du / n_u, a + du / n_u + dv / n_v, a + dv / n_v))
    return np.array(out)


def box_quads(box) -> np.ndarray:
    """(m, 4, 3) world quads of a box's six faces, each in BOX_TILES x BOX_TILES tiles."""
    R, c = np.asarray(box.T_world_box)[:3, :3], np.asarray(box.T_world_box)[:3, 3]
    h = 0.5 * np.asarray(box.size_m, float)
    faces = []
    for axis in range(3):
        u, v = [k for k in range(3) if k != axis]
        for sign in (-1.0, 1.0):
            corner = c + R[:, axis] * sign * h[axis] - R[:, u] * h[u] - R[:, v] * h[v]
            faces.append(_quad_tiles(corner, 2 * h[u] * R[:, u], 2 * h[v] * R[:, v], BOX_TILES, BOX_TILES))
    return np.vstack(faces)


def ground_quads(lo, hi, z: float):
    """(quads (m, 4, 3), rgb (m, 3)): a checkerboard of GROUND_TILE_M squares under [lo, hi] (x, y)."""
    t = GROUND_TILE_M
    x0, y0 = np.floor((lo[:2] - GROUND_MARGIN_M) / t) * t
    x1, y1 = np.ceil((hi[:2] + GROUND_MARGIN_M) / t) * t
    nx, ny = int(round((x1 - x0) / t)), int(round((y1 - y0) / t))
    quads = _quad_tiles(np.array([x0, y0, z]), np.array([x1 - x0, 0, 0]), np.array([0, y1 - y0, 0]), nx, ny)
    rgb = np.array([GROUND_COLORS[(i + j) % 2] for i in range(nx) for j in range(ny)])
    return quads, rgb


def scene_polygons(scene, max_faces: int = MAX_FACES):
    """Everything as flat polygons of 4 vertices (a triangle repeats its last vertex, so that one
    array holds the meshes and the boxes' and ground's quads, which then show no diagonal seam):
    (polys (m, 4, 3) world [m], rgb (m, 3), alpha (m,), lit (m,) bool: shaded or flat colour)."""
    polys, rgb, alpha, lit = [], [], [], []

    def add(p, colors, a, shaded):
        polys.append(p)
        rgb.append(colors if np.ndim(colors) == 2 else np.tile(colors, (len(p), 1)))
        alpha.append(np.full(len(p), a))
        lit.append(np.full(len(p), shaded))

    for body in scene.bodies:
        V, F = world_triangles(body, max_faces)
        add(V[np.column_stack([F, F[:, 2]])], body.color, 1.0, True)
    for box in scene.boxes:
        add(box_quads(box), box.color, BOX_ALPHA, True)
    if scene.ground_z_m is not None:
        lo, hi = scene_bounds(scene, max_faces)
        quads, colors = ground_quads(lo, hi, scene.ground_z_m)
        add(quads, colors, 1.0, False)  # flat: the checkerboard stays a checkerboard from any side
    return np.vstack(polys), np.vstack(rgb), np.concatenate(alpha), np.concatenate(lit)


def _limits(ax, scene, max_faces: int) -> None:
    """Equal scaling: a cube of the scene's largest extent about its centre (ground included)."""
    lo, hi = scene_bounds(scene, max_faces)
    if scene.ground_z_m is not None:
        lo[2] = min(lo[2], scene.ground_z_m)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * 1.02
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=ZOOM)


def draw_view(ax, scene, view: View, *, max_faces: int = MAX_FACES, polygons=None) -> dict:
    """Draw the scene on a 3D Axes from ``view``; returns the artists (``mesh``, ``pairs``).

    polygons: scene_polygons(scene) computed once for several views (they do not depend on the view).
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    polys, rgb, alpha, lit = scene_polygons(scene, max_faces) if polygons is None else polygons
    shaded = np.where(lit[:, None], shade(polys, rgb, view), rgb)
    rgba = np.column_stack([shaded, alpha])
    edges = rgba.copy()
    edges[alpha < 1, 3] = 0.0  # an opaque face's edge in its own colour hides the seams; a translucent one's none
    ax.computed_zorder = False
    mesh = Poly3DCollection(polys, facecolors=rgba, edgecolors=edges, linewidths=0.25, zorder=1)
    ax.add_collection3d(mesh)
    for box in scene.boxes:
        C = box_corners(box.size_m, box.T_world_box)
        segs = [(C[i], C[j]) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]
        ax.add_collection3d(Line3DCollection(segs, colors=[(*box.color, 0.9)], linewidths=0.8, zorder=2))
    pairs = [ax.plot(*np.column_stack([p.p_a_world_m, p.p_b_world_m]), color=PAIR_COLOR, lw=1.8, marker="o",
                     ms=3.5, zorder=5)[0] for p in scene.pairs]
    ax.set_proj_type("ortho")
    ax.view_init(elev=view.elev_deg, azim=view.azim_deg)
    _limits(ax, scene, max_faces)
    ax.set_axis_off()
    ax.set_title(view.title, fontsize=9, pad=0)
    return {"mesh": mesh, "pairs": pairs, "callouts": callouts(ax, scene.pairs)}


def callouts(ax, pairs) -> list:
    """Each pair's number in a column beside the robot, a leader line to its line's midpoint.

    The midpoints are projected to the axes' 2D frame (mplot3d's proj_transform at the current view);
    the right half of them (by image x; the middle one goes to the side of the panel's centre it
    lies on) get their numbers in the right column, the others in the left, each column in the
    midpoints' vertical order, CALLOUT_GAP apart (axes fraction).
    """
    from mpl_toolkits.mplot3d import proj3d

    if not pairs:
        return []
    to_axes = ax.transData + ax.transAxes.inverted()
    mids = [0.5 * (np.asarray(p.p_a_world_m) + np.asarray(p.p_b_world_m)) for p in pairs]
    uv = np.array([to_axes.transform(proj3d.proj_transform(*m, ax.get_proj())[:2]) for m in mids])
    order = list(np.argsort(uv[:, 0], kind="stable"))
    n_left = len(order) // 2 + (len(order) % 2 if uv[order[len(order) // 2], 0] < 0.5 else 0)
    columns = {False: order[:n_left], True: order[n_left:]}
    out = []
    for right in (False, True):
        ks = list(columns[right])
        ks.sort(key=lambda k: -uv[k, 1])
        if not ks:
            continue
        v = np.clip(uv[ks, 1], 0.05, 0.95)
        for i in range(1, len(v)):  # top to bottom, at least a gap apart
            v[i] = min(v[i], v[i - 1] - CALLOUT_GAP)
        v += max(0.0, 0.05 - v[-1])  # none below the panel
        u = 0.92 if right else 0.08
        for k, vk in zip(ks, v):
            out.append(ax.annotate(str(k + 1), xy=uv[k], xycoords="axes fraction", xytext=(u, vk),
                                   textcoords="axes fraction", ha="center", va="center", fontsize=8,
                                   fontweight="bold", color=PAIR_COLOR, zorder=7,
                                   bbox=dict(boxstyle="circle,pad=0.2", fc="white", ec=PAIR_COLOR, lw=0.8),
                                   arrowprops=dict(arrowstyle="-", color=PAIR_COLOR, lw=0.6, shrinkA=0, shrinkB=2)))
    return out


def legend_handles(scene) -> list:
    sides = {b.side for b in scene.bodies}
    names = {"left": "left limbs", "right": "right limbs", "trunk": "trunk"}
    handles = [Patch(facecolor=COLORS[s], label=names[s]) for s in ("left", "right", "trunk") if s in sides]
    handles += [Patch(facecolor=(*b.color, BOX_ALPHA), edgecolor=b.color, label=b.name) for b in scene.boxes]
    if scene.ground_z_m is not None:
        handles.append(Patch(facecolor=GROUND_COLORS[1], label=f"ground ({100 * GROUND_TILE_M:g} cm squares)"))
    if scene.pairs:
        handles.append(Line2D([], [], color=PAIR_COLOR, marker="o", ms=3.5, lw=1.8, label="closest pairs"))
    return handles


KEY_ROW_IN = 0.17  # a row of the colour key
PAIR_ROW_IN = 0.13  # a line of the numbered pairs


def _key_columns(scene, n_views: int) -> int:
    return min(len(legend_handles(scene)), 3 * n_views)


def _key_height_in(scene, n_views: int) -> float:
    rows = -(-len(legend_handles(scene)) // _key_columns(scene, n_views))
    return 0.1 + KEY_ROW_IN * rows + (0.08 + PAIR_ROW_IN * len(scene.pairs) if scene.pairs else 0.0)


def _key(fig, scene, n_views: int) -> None:
    """The colour key, and under it the numbered pairs, at the figure's bottom."""
    h = fig.get_figheight()
    handles = legend_handles(scene)
    rows = -(-len(handles) // _key_columns(scene, n_views))
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, _key_height_in(scene, n_views) / h),
               ncol=_key_columns(scene, n_views), fontsize=7, frameon=False, borderaxespad=0.2)
    if scene.pairs:
        lines = [f"{k}  {p.text}" for k, p in enumerate(scene.pairs, start=1)]
        top_in = _key_height_in(scene, n_views) - 0.1 - KEY_ROW_IN * rows
        fig.text(0.5, top_in / h, "\n".join(lines), va="top", ha="center", multialignment="left",
                 fontsize=7, color=PAIR_COLOR, family="monospace")


def figure_views(scene, views=tuple(VIEWS), *, max_faces: int = MAX_FACES, panel_in: float = 4.4,
                 polygons=None) -> Figure:
    """The views side by side (a square panel of ``panel_in`` inches each) under the scene's name,
    over one colour key and the numbered pairs."""
    key_in, title_in = _key_height_in(scene, len(views)), 0.45
    fig = Figure(figsize=(panel_in * len(views), title_in + panel_in + key_in))
    H = fig.get_figheight()
    polys = scene_polygons(scene, max_faces) if polygons is None else polygons
    w = 1.0 / len(views)
    for k, name in enumerate(views):
        ax = fig.add_axes((k * w, key_in / H, w, panel_in / H), projection="3d")
        draw_view(ax, scene, VIEWS[name], max_faces=max_faces, polygons=polys)
    fig.suptitle(scene.name, fontsize=10, y=1 - 0.05 / H, va="top")
    _key(fig, scene, len(views))
    return fig


def figure_view(scene, view: str = "front", **kw) -> Figure:
    """One view of the scene, with the name, key and pairs (figure_views' keywords)."""
    return figure_views(scene, (view,), **kw)


def write_views(scene, folder, stem: str = "scene3d", views=tuple(VIEWS), *, combined: bool = True,
                separate: bool = False, dpi: int = 110, max_faces: int = MAX_FACES) -> dict:
    """Write the views as PNG: ``<stem>.png`` (all views side by side) when ``combined``, and
    ``<stem>-<view>.png`` per view when ``separate``. Returns {"combined" | view name: Path}."""
    unknown = [v for v in views if v not in VIEWS]
    if unknown:
        raise ValueError(f"unknown views {unknown}; known: {', '.join(VIEWS)}")
    folder = Path(folder)
    (folder / stem).parent.mkdir(parents=True, exist_ok=True)
    polys = scene_polygons(scene, max_faces)
    out = {}
    if combined:
        out["combined"] = folder / f"{stem}.png"
        write_png(figure_views(scene, views, max_faces=max_faces, polygons=polys), out["combined"], dpi)
    if separate:
        for name in views:
            out[name] = folder / f"{stem}-{name}.png"
            write_png(figure_view(scene, name, max_faces=max_faces, polygons=polys), out[name], dpi)
    return out


__all__ = ["VIEWS", "View", "draw_view", "figure_view", "figure_views", "write_views", "scene_polygons"]
