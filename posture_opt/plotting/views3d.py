"""The 3D views of one answer, in one call for a report: the stills (plotting/scene3d.py) and the
offline page (plotting/scene_html.py) of the problem's robot at a design (model/scene.py).

    write_answer_views(problem, design, folder, stem, q=result.q, pairs=closest_pairs)
      -> {"png": <folder>/<stem>.png, "html": <folder>/<stem>.html}

The PNG holds the front, side and three-quarter views side by side (one key, the pairs numbered);
the HTML opens offline in a browser (the ``view`` extra's viser; without it, no page, and no "html"
key). A URDF robot is drawn from its visual meshes, a YAML robot (the paper's) from capsules along
its links; the ground is under the soles, the pushed object a box behind the palm targets.
"""

from __future__ import annotations

from pathlib import Path

from ..model.scene import problem_scene
from . import scene3d, scene_html


def write_answer_views(problem, design, folder, stem: str, *, q=None, pairs=(), geometry: str | None = None,
                       name: str | None = None, html: bool | None = None, dpi: int = 110) -> dict:
    """Write the answer's stills and page (module docstring); returns {"png": Path, "html": Path}.

    design: (n_design,) SI; q: (n,) rad (default: the problem's IK at the design); pairs: MarkedPairs
    (model/scene.py) to draw, e.g. the closest pairs and their signed distances; geometry: "visual",
    "collision" or "capsules" (default by robot); name: the title (default the problem's name);
    html: write the page (None: when viser is installed).
    """
    scene = problem_scene(problem, design, q=q, geometry=geometry, pairs=pairs, name=name)
    folder = Path(folder)
    out = {"png": scene3d.write_views(scene, folder, stem, dpi=dpi)["combined"]}
    if html or (html is None and scene_html.available()):
        out["html"] = scene_html.write_html(scene, folder / f"{stem}.html")
    return out


__all__ = ["write_answer_views"]
