"""The side-view stick figure: valid PNG/SVG files, and drawn data on the problem's contacts."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib
import numpy as np
import pytest

from posture_opt.plotting.side_view import draw_posture, figure_posture, side_points
from posture_opt.problem.build import load_problem

ROOT = Path(__file__).resolve().parents[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def problem():
    return load_problem(ROOT / "problems" / "paper-case3.yaml")


DESIGNS = {
    "initial": None,
    "case3-like": np.array([0.03, 0.61, np.radians(-1.0)]),
    "lean-back": np.array([0.12, 0.70, np.radians(-10.0)]),
}


def _posture(problem, design):
    design = problem.initial_design if design is None else design
    ev = problem.evaluate(design)
    assert problem.violations(ev).kinematic_ok[0]
    return ev["pose"], ev["q"]


def test_backend_is_agg():
    assert matplotlib.get_backend().lower() == "agg"


@pytest.mark.parametrize("name", list(DESIGNS), ids=list(DESIGNS))
def test_limb_lines_end_on_contact_targets(problem, name):
    """Each limb polyline runs from its first joint's frame to the contact target (x, z)."""
    pose, q = _posture(problem, DESIGNS[name])
    fig = matplotlib.figure.Figure()
    ax = fig.add_subplot()
    art = draw_posture(ax, problem, pose, q, label=name)
    T_joint = problem.f("joint_frames")(pose, q)
    for c, target in zip(problem.robot.contacts, problem.contacts):
        x, z = art["limbs"][c.name].get_data()
        assert np.hypot(x[-1] - target.position_m[0], z[-1] - target.position_m[2]) < 1e-9, c.name
        root = np.array(T_joint[c.chain[0]])[:3, 3]
        assert np.hypot(x[0] - root[0], z[0] - root[2]) < 1e-12, c.name
        style = art["limbs"][c.name].get_linestyle()
        assert style == ("--" if c.limb.startswith("left") else "-"), (c.name, style)
    cx, cz = art["cog"].get_data()
    assert (float(cx[0]), float(cz[0])) == (pose[0], pose[2])
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "z [m]"
    assert ax.get_aspect() == 1.0


def test_x_offset_shifts_drawn_data(problem):
    pose, q = _posture(problem, DESIGNS["case3-like"])
    fig = matplotlib.figure.Figure()
    ax = fig.add_subplot()
    art = draw_posture(ax, problem, pose, q, x_offset=0.5, forces=False, scene=False)
    pts = side_points(problem, pose, q)
    for c in problem.robot.contacts:
        x, z = art["limbs"][c.name].get_data()
        assert np.allclose(np.c_[x, z], pts["limbs"][c.name] + [0.5, 0.0], atol=1e-12)


def test_forces_drawn_once_per_point_and_labelled_in_newton(problem):
    pose, q = _posture(problem, None)
    fig = matplotlib.figure.Figure()
    ax = fig.add_subplot()
    art = draw_posture(ax, problem, pose, q)
    texts = [a["text"].get_text() for a in art["forces"] if a["text"] is not None]
    # two soles at different points, two palms at the same side-view point: three arrows, two labels
    assert len(art["forces"]) == 3
    assert sorted(texts) == sorted(["(80, 180) N each", "(-80, 0) N each"])
    assert sorted(len(a["contacts"]) for a in art["forces"]) == [1, 1, 2]
    heads = sorted((round(a["head_m"][0], 9), round(a["head_m"][1], 9)) for a in art["forces"])
    for a in art["forces"]:  # the arrow's length is the force times the scale, ending on the contact
        assert np.allclose(a["head_m"] - a["tail_m"], 1e-3 * np.array(a["force_N"]), atol=1e-15)
    expected = sorted({(round(t.position_m[0], 9), round(t.position_m[2], 9)) for t in problem.contacts})
    assert heads == expected


def test_figure_writes_valid_png_and_svg(problem, tmp_path):
    postures = [(name, *_posture(problem, d)) for name, d in DESIGNS.items()]
    fig = figure_posture(problem, postures, "paper-case3: three postures")
    png, svg = tmp_path / "posture.png", tmp_path / "posture.svg"
    fig.savefig(png, dpi=80)
    fig.savefig(svg)
    assert png.read_bytes()[:8] == PNG_SIGNATURE
    root = ET.parse(svg).getroot()
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels[:3] == list(DESIGNS)
    assert {"right limbs", "left limbs", "COG", "contact force"} <= set(labels)


def test_write_png_is_savefigs_pixels_in_rgb(problem, tmp_path):
    """plotting.save.write_png (one draw, RGB) against matplotlib's savefig (two layout passes,
    RGBA) on a constrained-layout figure: the same size and pixels, the dpi tag, the same bytes
    when written again, the figure's dpi given back."""
    from PIL import Image

    from posture_opt.plotting.save import save_figure, write_png

    postures = [(name, *_posture(problem, d)) for name, d in DESIGNS.items()]
    ref, mine = figure_posture(problem, postures, "three postures"), figure_posture(problem, postures, "three postures")
    ref.savefig(tmp_path / "ref.png", dpi=110)
    dpi0 = mine.dpi
    write_png(mine, tmp_path / "mine.png", 110)
    assert mine.dpi == dpi0
    a, b = Image.open(tmp_path / "ref.png"), Image.open(tmp_path / "mine.png")
    assert b.mode == "RGB" and a.size == b.size and round(b.info["dpi"][0]) == 110
    assert np.array_equal(np.asarray(a.convert("RGB")), np.asarray(b))
    assert np.asarray(a)[..., 3].min() == 255  # savefig's alpha was opaque everywhere: nothing lost
    again = figure_posture(problem, postures, "three postures")
    paths = save_figure(again, tmp_path / "f", "again", dpi=110, formats=("png", "svg"))
    assert [p.name for p in paths] == ["again.png", "again.svg"]
    assert paths[0].read_bytes() == (tmp_path / "mine.png").read_bytes()
    assert ET.parse(paths[1]).getroot().tag == "{http://www.w3.org/2000/svg}svg"
