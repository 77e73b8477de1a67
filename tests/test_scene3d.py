"""The 3D views (issue 20, item 5): the scene of a robot at a posture (model/scene.py,
model/link_geometry.py), its still images (plotting/scene3d.py) and its offline HTML page
(plotting/scene_html.py).

Checks: the G1's link frames and visual and collision placements, meshes and scales equal
Pinocchio's (its own URDF parser and kinematics) at the committed IPOPT answer and at random
postures; the paper robot's capsules run between its joint origins and contact points as the
problem's compiled Functions place them; the stills are written for the three views, each looking
the way its name says (the robot's left on the image's right from the front, x to the right from
the side), with every marked pair called out; the page holds every mesh, loads no http(s) URL
(statically, and in headless Chromium with the network off when Chromium is installed); bad
inputs are InputErrors naming the file, key and line.
"""

import json
import re

import numpy as np
import pytest

import posture_opt as po
from posture_opt.errors import InputError
from posture_opt.model import link_geometry
from posture_opt.model.loading import load_robot
from posture_opt.model.scene import Capsule, MarkedPair, Mesh, problem_scene, robot_scene

from conftest import PROBLEMS

ROOT = PROBLEMS.parent
TOL = 1e-9


def committed_design(problem, report: str, solver: str = "ipopt"):
    doc = json.loads((ROOT / "reports" / report / "results.json").read_text())
    r = next(r for r in doc["results"] if r["solver"] == solver)
    return problem.design_from_file_units([r["design"][v.report_name] for v in problem.design])


@pytest.fixture(scope="module")
def g1_problem():
    try:
        return po.load_problem(PROBLEMS / "g1-push-fixed.yaml")
    except po.InputError as exc:  # example-robot-data (the robots extra) not installed
        pytest.skip(str(exc))


@pytest.fixture(scope="module")
def paper_problem():
    return po.load_problem(PROBLEMS / "paper-case1.yaml")


@pytest.fixture(scope="module")
def paper_scene(paper_problem):
    d = committed_design(paper_problem, "paper/case1")
    body = problem_scene(paper_problem, d)
    pair = MarkedPair("r_palm / box", body.boxes[0].T_world_box[:3, 3] - [0.06, 0.2, 0.2],
                      body.boxes[0].T_world_box[:3, 3] - [0.06, 0.2, 0.0], -0.0125)
    return body.with_pairs([pair])


# ---- the scene's frames -------------------------------------------------------------------------
def _pinocchio_g1(robot):
    pin = pytest.importorskip("pinocchio")
    share = next(p for p in robot.urdf_path.parents if p.name == "example-robot-data").parent
    return pin, pin.buildModelsFromUrdf(str(robot.urdf_path), [str(share)], pin.JointModelFreeFlyer())


def _postures(problem, rng, n):
    robot = problem.robot
    d = committed_design(problem, "g1-push/fixed")
    yield problem.pose_of(d), np.ravel(problem.evaluate(d)["q"])
    lo = np.array([j.limits_rad[0] if j.limits_rad else -np.pi for j in robot.joints])
    hi = np.array([j.limits_rad[1] if j.limits_rad else np.pi for j in robot.joints])
    for _ in range(n):
        yield np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-np.pi, np.pi, 3)]), rng.uniform(lo, hi)


def test_g1_scene_frames_equal_pinocchio(g1_problem):
    """Every body's link frame, and its visual or collision element's placement, mesh file and
    scale, equal Pinocchio's (oMf of the link's BODY frame; oMg of the geometry) to 1e-9."""
    from test_urdf import pin_configuration

    robot = g1_problem.robot
    pin, (model, collision, visual) = _pinocchio_g1(robot)
    data = model.createData()
    worst = {"T_world_link": 0.0, "T_world_shape": 0.0}
    for pose, q in _postures(g1_problem, np.random.default_rng(0), 5):
        x = pin_configuration(model, robot, pose, q)
        pin.forwardKinematics(model, data, x)
        pin.updateFramePlacements(model, data)
        for kind, geom in (("visual", visual), ("collision", collision)):
            gdata = pin.GeometryData(geom)
            pin.updateGeometryPlacements(model, data, geom, gdata)
            scene = robot_scene(robot, pose, q, geometry=kind)
            by_link = {}
            for k, go in enumerate(geom.geometryObjects):
                by_link.setdefault(model.frames[go.parentFrame].name, []).append((go, gdata.oMg[k]))
            mine = {}
            for b in scene.bodies:
                mine.setdefault(b.link, []).append(b)
            assert sorted(mine) == sorted(by_link), kind
            for link, bodies in mine.items():
                oMf = data.oMf[model.getFrameId(link)].homogeneous
                assert len(bodies) == len(by_link[link]), (kind, link)
                for b, (go, oMg) in zip(bodies, by_link[link]):
                    worst["T_world_link"] = max(worst["T_world_link"], np.abs(b.T_world_link - oMf).max())
                    err = np.abs(b.T_world_shape - oMg.homogeneous).max()
                    worst["T_world_shape"] = max(worst["T_world_shape"], err)
                    if isinstance(b.shape, Mesh):
                        assert b.shape.path.resolve() == type(b.shape.path)(go.meshPath).resolve()
                        np.testing.assert_array_equal(b.shape.scale, go.meshScale)
    print(f"G1 scene vs Pinocchio, 6 postures, visual and collision: {worst}")
    assert max(worst.values()) < TOL, worst


def test_paper_capsules_run_between_the_joints(paper_problem):
    """Each capsule's two sphere centres are a joint origin and the next joint origin or contact point,
    world positions from the problem's own Functions (joint_frames, fk)."""
    d = committed_design(paper_problem, "paper/case1")
    pose, q = paper_problem.pose_of(d), np.ravel(paper_problem.evaluate(d)["q"])
    scene = problem_scene(paper_problem, d)
    points = [np.array(T)[:3, 3] for T in paper_problem.f("joint_frames")(pose, q)]
    points += [np.array(T)[:3, 3] for T in paper_problem.f("fk")(pose, q)]
    capsules = [b for b in scene.bodies if isinstance(b.shape, Capsule)]
    assert len(capsules) == 12  # thigh, shin, foot, upper arm, forearm, hand on each side
    for b in capsules:
        T = b.T_world_shape
        for end in (-0.5, 0.5):
            centre = T[:3, 3] + end * b.shape.length_m * T[:3, 2]
            assert min(np.linalg.norm(centre - p) for p in points) < 1e-12, b.link
    assert {b.side for b in capsules} == {"left", "right"}
    assert scene.ground_z_m == 0.0 and len(scene.boxes) == 1
    box = scene.boxes[0]  # the pushed object's face through the palm targets, 0.12 m deep along +x
    assert box.T_world_box[0, 3] - 0.5 * box.size_m[0] == pytest.approx(0.5164213562, abs=1e-9)


# ---- the stills -------------------------------------------------------------------------------
def test_stills_are_written_for_the_three_views(paper_scene, tmp_path):
    from PIL import Image

    from posture_opt.plotting.scene3d import VIEWS, write_views

    out = write_views(paper_scene, tmp_path, "paper", separate=True, dpi=60)
    assert set(out) == {"combined", "front", "side", "three_quarter"}
    sizes = {k: Image.open(p).size for k, p in out.items()}
    for name in VIEWS:
        assert out[name].name == f"paper-{name}.png"
        assert sizes[name][0] == round(60 * 4.4)  # one square panel
    assert sizes["combined"][0] == 3 * sizes["front"][0]
    pixels = {k: np.asarray(Image.open(p).convert("RGB"), float) for k, p in out.items() if k != "combined"}
    assert all(np.std(px) > 10 for px in pixels.values())  # something drawn
    assert np.abs(pixels["front"] - pixels["side"]).mean() > 5  # and drawn differently


@pytest.mark.parametrize("view", ["front", "side", "three_quarter"])
def test_each_view_looks_where_its_name_says(paper_scene, view):
    """The camera of each view, and where world directions land in the image: from the front the
    robot's left (+y) is on the right and z up; from the side x is to the right; every pair has its
    numbered callout."""
    from mpl_toolkits.mplot3d import proj3d

    from posture_opt.plotting.scene3d import VIEWS, figure_view

    fig = figure_view(paper_scene, view)
    ax = fig.axes[0]
    assert (ax.elev, ax.azim) == (VIEWS[view].elev_deg, VIEWS[view].azim_deg)
    assert ax.get_title() == VIEWS[view].title

    def image_xy(p):
        return np.array(proj3d.proj_transform(*p, ax.get_proj())[:2])

    o = paper_scene.boxes[0].T_world_box[:3, 3]
    right = {"front": [0, 1, 0], "side": [1, 0, 0], "three_quarter": [1, 1, 0]}[view]
    assert (image_xy(o + right) - image_xy(o))[0] > 0
    assert (image_xy(o + [0, 0, 1]) - image_xy(o))[1] > 0
    texts = [t for t in ax.texts if t.get_text() == "1"]
    assert len(texts) == len(paper_scene.pairs) == 1


# ---- the page ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def g1_page(g1_problem, tmp_path_factory):
    pytest.importorskip("viser")
    from posture_opt.plotting.scene_html import write_html

    d = committed_design(g1_problem, "g1-push/fixed")
    scene = problem_scene(g1_problem, d)
    scene = scene.with_pairs([MarkedPair("left_wrist_pitch_link / box", scene.bodies[-1].T_world_shape[:3, 3],
                                         scene.boxes[0].T_world_box[:3, 3], -0.0315)])
    path = write_html(scene, tmp_path_factory.mktemp("page") / "g1.html", max_faces=500)
    return scene, path


def test_page_holds_every_mesh_and_names_no_url(g1_page):
    from posture_opt.plotting.meshes import shape_triangles
    from posture_opt.plotting.scene_html import embedded_messages

    scene, path = g1_page
    page = path.read_text()
    messages = embedded_messages(page)
    meshes = [m for m in messages if m["type"] == "MeshMessage"]
    assert len(meshes) == len(scene.bodies) == 35
    placed = {m["name"]: m for m in messages if m["type"] == "SetPositionMessage"}
    for m, b in zip(meshes, scene.bodies):  # each body's triangles, at its place
        V, F = shape_triangles(b.shape, 500)
        assert m["name"].endswith(b.link)
        np.testing.assert_array_equal(m["props"]["vertices"].reshape(-1, 3), V.astype(np.float32))
        np.testing.assert_array_equal(m["props"]["faces"].reshape(-1, 3), F)
        np.testing.assert_allclose(placed[m["name"]]["position"], b.T_world_shape[:3, 3], atol=1e-12)
    assert any(m["type"] == "LabelMessage" and "-31.5 mm" in m["props"]["text"] for m in messages)
    outer = re.sub(r'window\.__VISER_EMBED_DATA__="[^"]*"', "", page)
    outer = re.sub(r'data-p="[^"]*"', "", outer)  # the client's compressed code (its own, checked below)
    assert not re.findall(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:|//)""", outer, re.I)
    assert not re.findall(r"url\(\s*['\"]?(?:https?:|//)", outer, re.I)
    assert "http" not in json.dumps(messages, default=str)
    assert "g1-push-fixed" in outer and "-31.5 mm" in outer  # the key overlay


def test_page_opens_offline_in_chromium(g1_page, tmp_path):
    import browser

    if browser.chromium() is None:
        pytest.skip("Chromium is not installed (apt-get install chromium)")
    _scene, path = g1_page
    urls, png, errors = browser.page_requests(path, settle_s=8.0)
    print("page requests:", [u[:60] for u in urls])
    assert urls and urls[0] == path.resolve().as_uri()
    assert browser.remote(urls) == [] and errors == []
    (tmp_path / "shot.png").write_bytes(png)
    from PIL import Image

    assert Image.open(tmp_path / "shot.png").size[0] == 1280


# ---- bad inputs -------------------------------------------------------------------------------
URDF = """<robot name="r">
  <link name="base"><visual><geometry><mesh filename="{mesh}"/></geometry></visual></link>
  <link name="arm"><visual><origin xyz="0 0 -0.1"/><geometry><box size="0.1 0.1 0.2"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 -0.2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
"""


def _robot(folder, mesh):
    (folder / "r.urdf").write_text(URDF.format(mesh=mesh))
    (folder / "r.yaml").write_text("urdf: r.urdf\nbase: base\ncontacts:\n  - {name: tip, limb: right_arm, kind: palm, "
                                   "parent: arm, origin_m: [0, 0, -0.2]}\n")
    return load_robot(folder / "r.yaml")


def test_a_missing_mesh_names_the_urdf_the_element_and_its_line(tmp_path):
    robot = _robot(tmp_path, "package://nowhere/meshes/base.stl")
    with pytest.raises(InputError) as e:
        robot_scene(robot, np.zeros(6), np.zeros(1))
    err = e.value
    assert err.file.endswith("r.urdf") and err.line == 2
    assert err.key == 'link[@name="base"]/visual[1]/geometry/mesh/@filename'
    assert "package://nowhere/meshes/base.stl" in err.found


def test_package_meshes_resolve_under_a_folder_of_that_name(tmp_path):
    import trimesh

    pkg = tmp_path / "share" / "my_robot"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    trimesh.creation.box(extents=(0.2, 0.1, 0.1)).export(pkg / "meshes" / "base.stl")
    robot = _robot(pkg / "urdf", "package://my_robot/meshes/base.stl")
    scene = robot_scene(robot, np.zeros(6), np.array([0.3]))
    assert [type(b.shape).__name__ for b in scene.bodies] == ["Mesh", "Box"]
    assert scene.bodies[0].shape.path == pkg / "meshes" / "base.stl"
    c, s = np.cos(0.3), np.sin(0.3)  # the arm turned 0.3 rad about y, its box 0.1 m down its own z
    np.testing.assert_allclose(scene.bodies[1].T_world_shape[:3, 3], [0, 0, -0.2] + 0.1 * np.array([-s, 0, -c]),
                               atol=1e-15)
    assert robot_scene(robot, np.zeros(6), np.zeros(1), geometry="capsules").bodies  # any robot has capsules


@pytest.mark.parametrize("kw, key", [({"geometry": "wire"}, "geometry"), ({"geometry": "capsules",
                                                                             "capsule_radius_m": -0.01},
                                                                            "capsule_radius_m")],
                         ids=["unknown geometry", "negative radius"])
def test_bad_scene_arguments(paper_problem, kw, key):
    with pytest.raises(InputError) as e:
        robot_scene(paper_problem.robot, np.zeros(6), np.zeros(paper_problem.robot.n_joints), **kw)
    assert e.value.key == key


def test_a_yaml_robot_has_no_meshes(paper_problem):
    with pytest.raises(InputError) as e:
        robot_scene(paper_problem.robot, np.zeros(6), np.zeros(18), geometry="visual")
    assert "capsules" in e.value.expected


def test_urdf_without_elements_of_the_kind(tmp_path):
    robot = _robot(tmp_path, "x.stl")
    with pytest.raises(InputError) as e:
        robot_scene(robot, np.zeros(6), np.zeros(1), geometry="collision")
    assert "<collision>" in e.value.expected and e.value.file.endswith("r.urdf")
    assert link_geometry.resolve_mesh(tmp_path / "r.urdf", "x.stl") is None


def test_one_call_writes_an_answers_views(paper_problem, tmp_path):
    """write_answer_views: the problem's robot at a design, the stills and the page in one call."""
    pytest.importorskip("viser")
    from PIL import Image

    from posture_opt.plotting.scene_html import embedded_messages
    from posture_opt.plotting.views3d import write_answer_views

    d = committed_design(paper_problem, "paper/case1")
    out = write_answer_views(paper_problem, d, tmp_path / "views", "ipopt", name="paper-case1: ipopt")
    assert out == {"png": tmp_path / "views" / "ipopt.png", "html": tmp_path / "views" / "ipopt.html"}
    assert Image.open(out["png"]).size[0] == 3 * round(110 * 4.4)
    page = out["html"].read_text()
    assert "paper-case1: ipopt" in page and "capsules geometry" in page
    assert sum(m["type"] == "MeshMessage" for m in embedded_messages(page)) == 15
