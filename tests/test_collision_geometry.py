"""The collision geometry and distance layer (model/collision.py, collision_fit.py, distance.py,
collision_eval.py), checked against independent computations:
- the distance formulas: numpy = CasADi to 1e-12 on random inputs; never above coal's exact
  primitive distances and within the stated smoothing below them; negative when coal finds the
  shapes penetrating;
- the numpy forward kinematics of the bodies = model/robot.py's CasADi one;
- the fits contain their meshes (points sampled on the meshes' surfaces), and the cache gives the
  same primitives bit for bit;
- at 1000 random configurations of the G1 within its joint limits, no primitive distance of a
  checked pair is larger than coal's distance between the two links' meshes (Pinocchio's
  GeometryModel of the URDF; tests/collision_oracle.py); a small URDF with a box, a cylinder, a
  sphere and a mesh the same against coal's exact shapes;
- at the committed G1 answers (reports/g1-push/), every checked pair whose meshes coal finds
  intersecting is negative here, the crossing forearms among them;
- the robot files' collision keys: overrides, ignored pairs, an SRDF, collision: false, and bad
  inputs as InputErrors naming file, key and line.
"""

import json
import math

import casadi as ca
import numpy as np
import pytest
import yaml

from posture_opt.errors import InputError
from posture_opt.model import collision, collision_eval, collision_fit
from posture_opt.model import distance as dist
from posture_opt.model.kinematics import forward_kinematics
from posture_opt.model.loading import load_robot

from conftest import PROBLEMS

ROOT = PROBLEMS.parent
G1 = PROBLEMS / "robots" / "g1.yaml"
PAPER = PROBLEMS / "robots" / "humanoid18.yaml"
N_CONFIGS = 1000
COAL_TOL_M = 1e-6  # coal's floating point on a mesh distance; the fit itself promises 0
AGREE = 1e-12


@pytest.fixture(scope="module")
def g1():
    try:
        robot = load_robot(G1)
    except InputError as exc:  # example-robot-data (the robots extra) not installed
        pytest.skip(str(exc))
    return robot, collision.robot_geometry(robot)


@pytest.fixture(scope="module")
def g1_oracle(g1):
    pytest.importorskip("pinocchio")
    from collision_oracle import CoalOracle

    return CoalOracle(g1[0])


# ---- the formulas ---------------------------------------------------------------------------------------
def _random_inputs(rng, n):
    vec = lambda: tuple(rng.normal(scale=0.3, size=(3, n)))  # noqa: E731
    return {"a1": vec(), "b1": vec(), "a2": vec(), "b2": vec(), "r1": rng.uniform(0.01, 0.1, n),
            "r2": rng.uniform(0.01, 0.1, n)}


def _box(rng):
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Q[:, 0] *= np.sign(np.linalg.det(Q))
    return dist.Box(tuple(rng.normal(scale=0.1, size=3)), tuple(rng.uniform(0.05, 0.5, 3)), tuple(map(tuple, Q)))


PLANE = dist.HalfSpace((0.6, 0.0, 0.8), 0.05)
FORMULAS = {
    "sphere-sphere": lambda o, x, box: dist.sphere_sphere(o, x["a1"], x["r1"], x["a2"], x["r2"]),
    "sphere-capsule": lambda o, x, box: dist.sphere_capsule(o, x["a1"], x["r1"], x["a2"], x["b2"], x["r2"]),
    "capsule-capsule": lambda o, x, box: dist.capsule_capsule(o, x["a1"], x["b1"], x["r1"], x["a2"], x["b2"], x["r2"]),
    "sphere-halfspace": lambda o, x, box: dist.sphere_halfspace(o, x["a1"], x["r1"], PLANE),
    "capsule-halfspace": lambda o, x, box: dist.capsule_halfspace(o, x["a1"], x["b1"], x["r1"], PLANE),
    "sphere-box": lambda o, x, box: dist.sphere_box(o, x["a1"], x["r1"], box),
    "capsule-box": lambda o, x, box: dist.capsule_box(o, x["a1"], x["b1"], x["r1"], box),
}


def _casadi_of(formula, box, n):
    """The formula as a CasADi Function of SX columns (one row per input), evaluated on x."""
    sym = {k: (tuple(ca.SX.sym(f"{k}{c}", n) for c in "xyz") if k[0] in "ab" else ca.SX.sym(k, n))
           for k in ("a1", "b1", "a2", "b2", "r1", "r2")}
    flat = [s for v in sym.values() for s in (v if isinstance(v, tuple) else (v,))]
    return ca.Function("f", flat, [formula(dist.CASADI, sym, box)])


@pytest.mark.parametrize("name", list(FORMULAS))
def test_numpy_and_casadi_agree(name):
    rng = np.random.default_rng(7)
    n, box = 400, _box(rng)
    x = _random_inputs(rng, n)
    f = _casadi_of(FORMULAS[name], box, n)
    args = [c for v in x.values() for c in (v if isinstance(v, tuple) else (v,))]
    got_ca = np.array(f(*args)).ravel()
    got_np = FORMULAS[name](dist.NUMPY, x, box)
    assert np.abs(got_ca - got_np).max() <= AGREE


def _coal_capsule(a, b, r):
    import coal

    a, b = np.asarray(a, float), np.asarray(b, float)
    z = (b - a) / np.linalg.norm(b - a)
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    return coal.Capsule(r, float(np.linalg.norm(b - a))), coal.Transform3s(R, (a + b) / 2)


def _coal_shapes(name, x, k, box):
    """The two coal shapes (and placements) of input k of a formula."""
    import coal

    first = name.split("-")[0]
    p = (lambda v: np.array([v[0][k], v[1][k], v[2][k]]))  # noqa: E731
    one = (coal.Sphere(x["r1"][k]), coal.Transform3s(np.eye(3), p(x["a1"]))) if first == "sphere" else \
        _coal_capsule(p(x["a1"]), p(x["b1"]), x["r1"][k])
    other = name.split("-")[1]
    if other == "sphere":
        two = coal.Sphere(x["r2"][k]), coal.Transform3s(np.eye(3), p(x["a2"]))
    elif other == "capsule":
        two = _coal_capsule(p(x["a2"]), p(x["b2"]), x["r2"][k])
    elif other == "halfspace":
        two = coal.Halfspace(np.array(PLANE.normal), PLANE.offset_m), coal.Transform3s()
    else:
        two = coal.Box(*box.size_m), coal.Transform3s(np.array(box.R_world_box), np.array(box.centre_m))
    return one, two


SMOOTHING = {"capsule-capsule": 5, "capsule-halfspace": 2, "capsule-box": 28}  # softmin terms


@pytest.mark.parametrize("name", list(FORMULAS))
def test_formulas_are_coal_distances_lowered_by_at_most_the_smoothing(name):
    """Separated shapes: coal - (tau ln n + eta) <= ours <= coal. Penetrating: ours < 0."""
    coal = pytest.importorskip("coal")
    rng = np.random.default_rng(11)
    n, box = 300, _box(rng)
    x = _random_inputs(rng, n)
    ours = FORMULAS[name](dist.NUMPY, x, box)
    slack = dist.TAU_M * math.log(SMOOTHING.get(name, 1)) + dist.ETA_M + 1e-9
    for k in range(n):
        (g1, M1), (g2, M2) = _coal_shapes(name, x, k, box)
        d = coal.distance(g1, M1, g2, M2, coal.DistanceRequest(), coal.DistanceResult())
        if d > 1e-9:
            assert d - slack <= ours[k] <= d + 1e-12, (k, d, ours[k])
        elif d < -1e-9:
            assert ours[k] < 0, (k, d, ours[k])


# ---- kinematics -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("path", [PAPER, G1], ids=["paper", "g1"])
def test_numpy_body_frames_are_the_casadi_ones(path):
    try:
        robot = load_robot(path)
    except InputError as exc:
        pytest.skip(str(exc))
    bodies = (robot.base, *(j.name for j in robot.joints))
    rng = np.random.default_rng(3)
    pose = np.column_stack([rng.uniform(-0.5, 0.5, (20, 3)), rng.uniform(-np.pi, np.pi, (20, 3))])
    q = rng.uniform(-np.pi, np.pi, (20, robot.n_joints))
    T_np = collision_eval.body_transforms_np(robot, bodies, pose, q)
    P, Q = ca.SX.sym("p", 6), ca.SX.sym("q", robot.n_joints)
    fk = ca.Function("fk", [P, Q], [forward_kinematics(robot, P, Q).T_world_link[b] for b in bodies])
    for k in range(len(pose)):
        T_ca = np.stack([np.array(T) for T in fk(pose[k], q[k])])
        assert np.abs(T_ca - T_np[k]).max() <= AGREE


def test_self_distances_numpy_and_casadi_agree_on_the_g1(g1):
    robot, geom = g1
    objects = (dist.HalfSpace(), dist.Box((0.45, 0.0, 0.1), (0.2, 0.6, 0.4)))
    f = collision_eval.distance_function(robot, geom, objects)
    rng = np.random.default_rng(5)
    pose = np.column_stack([rng.uniform(-0.2, 0.2, (5, 3)), rng.uniform(-0.5, 0.5, (5, 3))])
    q = _random_q(robot, rng, 5)
    T = collision_eval.body_transforms_np(robot, geom.bodies, pose, q)
    d_self, d_env = collision_eval.self_distances_np(geom, T), collision_eval.environment_distances_np(geom, T, objects)
    for k in range(5):
        got_self, got_env = f(pose[k], q[k])
        assert np.abs(np.array(got_self).ravel() - d_self[k]).max() <= AGREE
        assert np.abs(np.array(got_env).ravel() - d_env[k].ravel()).max() <= AGREE


@pytest.mark.parametrize("path", [PAPER, G1], ids=["paper", "g1"])
def test_jacobians_are_the_finite_differences_and_bounded_at_parallel_links(path):
    """d(distance)/dq by CasADi = central differences of the numpy batch at random postures; at the
    zero posture (many capsules exactly parallel) every entry is finite and below the lever arm
    (|d d / d q| <= 2 m per rad for these robots), not the 1/DEN of a clamp tie."""
    try:
        robot = load_robot(path)
    except InputError as exc:
        pytest.skip(str(exc))
    geom = collision.robot_geometry(robot)
    objects = (dist.HalfSpace(), dist.Box((0.45, 0.0, 0.1), (0.2, 0.6, 0.4)))
    P, Q = ca.SX.sym("p", 6), ca.SX.sym("q", robot.n_joints)
    frames = forward_kinematics(robot, P, Q)
    d = ca.vertcat(collision_eval.self_distances_sx(geom, frames),
                   collision_eval.environment_distances_sx(geom, frames, objects))
    J = ca.Function("J", [P, Q], [ca.jacobian(d, Q)])
    assert np.abs(np.array(J(np.zeros(6), np.zeros(robot.n_joints)))).max() <= 2.0

    def d_np(q):
        T = collision_eval.body_transforms_np(robot, geom.bodies, np.zeros((len(q), 6)), q)
        return np.hstack([collision_eval.self_distances_np(geom, T),
                          collision_eval.environment_distances_np(geom, T, objects).reshape(len(q), -1)])

    q0, h = _random_q(robot, np.random.default_rng(8), 3), 1e-6
    for q in q0:
        steps = np.eye(robot.n_joints) * h
        fd = (d_np(q + steps) - d_np(q - steps)).T / (2 * h)
        assert np.abs(np.array(J(np.zeros(6), q)) - fd).max() <= 1e-5


# ---- the fits -----------------------------------------------------------------------------------------------
def _outside_m(points, fits) -> float:
    """How far the worst point lies outside the union of the primitives [m] (<= 0: all inside)."""
    return float(np.min([collision_fit.segment_distances(points, np.array(f.a_m), np.array(f.b_m)) - f.radius_m
                         for f in fits], axis=0).max())


def _g1_mesh_paths(robot):
    from posture_opt.model import collision_urdf

    return sorted({c.mesh_path for c in collision_urdf.read_collisions(robot.urdf_path) if c.kind == "mesh"})


def test_fits_contain_the_g1_meshes(g1):
    """Points sampled on every collision mesh's surface (20,000 each) lie in its primitives."""
    import trimesh

    worst = -np.inf
    for path in _g1_mesh_paths(g1[0]):
        mesh = collision_fit.read_mesh(path)
        points, _ = trimesh.sample.sample_surface(mesh, 20_000, seed=1)
        worst = max(worst, _outside_m(np.vstack([points, mesh.vertices]), collision_fit.mesh_primitives(path)))
    print(f"G1 meshes: the worst surface point is {-worst * 1e3:.3f} mm inside its primitives")
    assert worst <= -collision_fit.PAD_M


def test_box_and_cylinder_primitives_contain_them():
    import trimesh

    box = trimesh.creation.box(extents=(0.3, 0.1, 0.05))
    assert _outside_m(np.asarray(box.vertices), collision._box_fits((0.3, 0.1, 0.05))) <= 0
    for r, length in ((0.03, 0.2), (0.05, 0.03)):
        h, rho = collision.cylinder_capsule(r, length)
        phi = np.linspace(0, 2 * np.pi, 64)
        rim = np.concatenate([np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(64, z)])
                              for z in (-length / 2, length / 2)])
        fit = collision_fit.Fitted((0.0, 0.0, -h), (0.0, 0.0, h), rho)
        assert _outside_m(rim, [fit]) <= 1e-15


def test_cache_gives_the_same_fit_bit_for_bit(g1, tmp_path, monkeypatch):
    monkeypatch.setenv(collision_fit.CACHE_ENV, str(tmp_path))
    path = next(p for p in _g1_mesh_paths(g1[0]) if "ankle_pitch" in p.name)
    cold = collision_fit.mesh_primitives(path)
    assert len(list(tmp_path.glob("*.json"))) == 1
    assert collision_fit.mesh_primitives(path) == cold  # from the cache: equal floats, bit for bit
    assert collision_fit.mesh_primitives(path, use_cache=False) == cold  # a fresh fit: deterministic
    next(tmp_path.glob("*.json")).write_text("{broken")
    assert collision_fit.mesh_primitives(path) == cold  # a damaged entry is fitted again


# ---- against coal on the G1's meshes ----------------------------------------------------------------------
def _random_q(robot, rng, n):
    lo = np.array([j.limits_rad[0] if j.limits_rad else -np.pi for j in robot.joints])
    hi = np.array([j.limits_rad[1] if j.limits_rad else np.pi for j in robot.joints])
    return rng.uniform(lo, hi, (n, robot.n_joints))


def containment_excess(robot, geom, oracle, pose, q):
    """max over configurations and checked pairs of (primitive distance - coal mesh distance) [m],
    and how many pairs needed the mesh distance (the hull's, which is below it, was not enough)."""
    d = collision_eval.link_distances_np(geom, collision_eval.body_transforms_np(robot, geom.bodies, pose, q))
    worst, slow = -np.inf, 0
    for k in range(len(q)):
        hull = oracle.distances(pose[k], q[k], geom.pairs, "hull")
        for m in np.flatnonzero(d[k] > hull - 1e-5):  # the hull may not be enough: the exact mesh distance
            slow += 1
            worst = max(worst, d[k, m] - oracle.link_distance(geom.pairs[m], "mesh"))
    return worst, slow


def test_g1_primitives_are_never_closer_than_coal_says_the_meshes_are(g1, g1_oracle):
    robot, geom = g1
    rng = np.random.default_rng(2026)
    q = _random_q(robot, rng, N_CONFIGS)
    pose = np.column_stack([rng.uniform(-0.3, 0.3, (N_CONFIGS, 3)), rng.uniform(-np.pi, np.pi, (N_CONFIGS, 3))])
    worst, slow = containment_excess(robot, geom, g1_oracle, pose, q)
    print(f"G1, {N_CONFIGS} configurations x {len(geom.pairs)} pairs: {slow} needed the mesh distance; "
          f"worst primitive - mesh distance among them {worst * 1e3:.3f} mm")
    assert worst <= COAL_TOL_M


def _answer(res):
    pose = np.array([res["pose"][k] for k in ("Px", "Py", "Pz")] +
                    [np.radians(res["pose"][k]) for k in ("Rx_deg", "Ry_deg", "Rz_deg")])
    return pose, np.radians([j["angle_deg"] for j in res["joints"]])


def _arm_side(link: str):
    return link.split("_")[0] if any(w in link for w in ("shoulder", "elbow", "wrist")) else None


@pytest.mark.parametrize("case", ["fixed", "max"])
def test_committed_g1_answers_collide_where_coal_says(g1, g1_oracle, case):
    """Every checked pair whose meshes intersect (coal: distance 0) is negative here; the fixed
    forces' answers cross the forearms (a left arm link into a right arm link)."""
    robot, geom = g1
    crossing = set()
    for res in json.loads((ROOT / "reports" / "g1-push" / case / "results.json").read_text())["results"]:
        pose, q = _answer(res)
        ours = collision_eval.link_distances_np(geom, collision_eval.body_transforms_np(
            robot, geom.bodies, pose[None], q[None]))[0]
        mesh = g1_oracle.distances(pose, q, geom.pairs, "mesh")
        hits = [(geom.pairs[k], ours[k]) for k in np.flatnonzero(mesh <= 0)]
        print(case, res["solver"], "intersecting meshes (ours, mm):", [(p, round(d * 1e3, 1)) for p, d in hits])
        assert all(d < 0 for _, d in hits)
        crossing |= {p for p, _ in hits if {_arm_side(p[0]), _arm_side(p[1])} == {"left", "right"}}
    if case == "fixed":
        assert crossing, "no forearm crossing found at the fixed forces' answers"


def test_pairs_in_contact_at_zero_are_reported(g1):
    robot, geom = g1
    zero = collision_eval.link_distances_np(geom, collision_eval.body_transforms_np(
        robot, geom.bodies, np.zeros((1, 6)), np.zeros((1, robot.n_joints))))[0]
    assert np.all(zero > 0)
    touching = [e for e in geom.excluded if e.reason == "in contact at zero"]
    assert all(e.distance_m <= 0 for e in touching)
    adjacent = {tuple(sorted((j.parent, j.name))) for j in robot.joints}
    body = {p.link: p.body for p in geom.primitives}
    assert not any(tuple(sorted((body[a], body[b]))) in adjacent for a, b in geom.pairs)


# ---- a small URDF robot: every element kind, an SRDF, the robot file's keys ---------------------------------
ARM = """<?xml version="1.0"?>
<robot name="arms">
  <link name="pelvis"><collision><origin xyz="0 0 0.05" rpy="0.1 0.2 0.3"/><geometry><box size="0.2 0.3 0.1"/>
  </geometry></collision></link>
{limbs}
</robot>
"""
LIMB = """  <link name="{s}1"><collision><origin xyz="0 0 -0.1" rpy="0.3 0 0"/>
    <geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>
  <link name="{s}2"><collision><origin xyz="0.02 0 -0.1"/><geometry><mesh filename="part.stl" scale="1 1 2"/></geometry>
  </collision></link>
  <link name="{s}3"><collision><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><origin xyz="0 0 -0.05"/><geometry><box size="0.05 0.05 0.12"/></geometry></collision></link>
  <link name="{s}tool"><collision><origin xyz="0 0.02 0"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="{s}j1" type="revolute"><parent link="pelvis"/><child link="{s}1"/><origin xyz="0 {y} 0"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="{s}j2" type="revolute"><parent link="{s}1"/><child link="{s}2"/><origin xyz="0 0 -0.22" rpy="0 0.4 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="{s}j3" type="revolute"><parent link="{s}2"/><child link="{s}3"/><origin xyz="0 0 -0.25"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="{s}fix" type="fixed"><parent link="{s}3"/><child link="{s}tool"/><origin xyz="0 0 -0.1" rpy="0 0 0.5"/>
  </joint>"""


def write_arms(folder, collision_key=None, srdf=None, mesh="part.stl"):
    """Two 3-link arms on a pelvis, every collision kind URDF has (the mesh an STL written here)."""
    import trimesh

    part = trimesh.creation.annulus(r_min=0.02, r_max=0.05, height=0.06)  # a ring: a concave mesh
    part.export(folder / "part.stl")
    limbs = "\n".join(LIMB.format(s=s, y=y) for s, y in (("l", 0.2), ("r", -0.2)))
    (folder / "arms.urdf").write_text(ARM.format(limbs=limbs).replace("part.stl", mesh))
    doc = {"urdf": "arms.urdf", "base": "pelvis",
           "contacts": [{"name": "c", "limb": "left_arm", "kind": "palm", "parent": "l3"}]}
    if collision_key is not None:
        doc["collision"] = collision_key
    if srdf is not None:
        (folder / "arms.srdf").write_text(srdf)
    (folder / "arms.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return folder / "arms.yaml"


def test_urdf_element_kinds_are_never_closer_than_coal_says(tmp_path):
    pytest.importorskip("pinocchio")
    from collision_oracle import CoalOracle

    robot = load_robot(write_arms(tmp_path))
    geom = collision.robot_geometry(robot)
    assert {p.source for p in geom.primitives} == {"box", "cylinder", "mesh part.stl", "sphere"}
    rng = np.random.default_rng(4)
    q = _random_q(robot, rng, 300)
    pose = np.zeros((300, 6))
    worst, _ = containment_excess(robot, geom, CoalOracle(robot), pose, q)
    assert worst <= COAL_TOL_M


def test_capsule_elements_are_read_as_they_are(tmp_path):
    """<capsule radius length> (Drake's and Gazebo's extension, along the shape's z) is a capsule."""
    from posture_opt.model import collision_urdf

    text = ('<robot name="c"><link name="a"><collision><origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/>'
            '<geometry><capsule radius="0.1" length="0.4"/></geometry></collision></link></robot>')
    (tmp_path / "c.urdf").write_text(text)
    (c,) = collision_urdf.read_collisions(tmp_path / "c.urdf")
    (p,) = collision._element_primitives(c, "a", np.eye(4))
    np.testing.assert_allclose([p.a_m, p.b_m], [[0, 0.2, 1], [0, -0.2, 1]], atol=1e-15)
    assert p.radius_m == 0.1 and p.source == "capsule"


def test_srdf_beside_the_urdf_is_read(tmp_path):
    srdf = '<robot name="arms"><disable_collisions link1="l3" link2="r3" reason="Never"/></robot>'
    geom = collision.robot_geometry(load_robot(write_arms(tmp_path, srdf=srdf)))
    assert collision.ExcludedPair(("l3", "r3"), "srdf") in geom.excluded
    assert ("l3", "r3") not in geom.pairs


def test_robot_file_overrides_shapes_and_ignores_pairs(tmp_path):
    key = {"links": {"ltool": [{"kind": "capsule", "from_m": [0, 0, 0], "to_m": [0.1, 0, 0], "radius_m": 0.01}],
                     "r2": []},
           "ignore_pairs": [["l1", "r1"]]}
    robot = load_robot(write_arms(tmp_path, key))
    geom = collision.robot_geometry(robot)
    tool = [p for p in geom.primitives if p.link == "ltool"]
    assert len(tool) == 1 and tool[0].source == "robot file" and tool[0].body == "lj3"
    # ltool hangs on l3 by the fixed joint: origin (0, 0, -0.1), yaw 0.5 rad
    np.testing.assert_allclose(tool[0].b_m, [0.1 * math.cos(0.5), 0.1 * math.sin(0.5), -0.1], atol=1e-15)
    assert not any(p.link == "r2" for p in geom.primitives)
    assert collision.ExcludedPair(("l1", "r1"), "ignored") in geom.excluded


def test_collision_false_means_no_geometry(tmp_path):
    assert collision.robot_geometry(load_robot(write_arms(tmp_path, False, mesh="nowhere.stl"))) is None


@pytest.mark.parametrize("case", ["missing mesh", "override link", "ignored link", "srdf link"])
def test_bad_collision_inputs_name_file_key_and_line(tmp_path, case):
    kwargs = {"missing mesh": {"mesh": "meshes/nowhere.stl"},
              "override link": {"collision_key": {"links": {"nolink": []}}},
              "ignored link": {"collision_key": {"ignore_pairs": [["l1", "nolink"]]}},
              "srdf link": {"srdf": '<robot name="a">\n<disable_collisions link1="l1" link2="nolink"/></robot>'}}[case]
    robot = load_robot(write_arms(tmp_path, **kwargs))
    with pytest.raises(InputError) as info:
        collision.robot_geometry(robot)
    err = info.value
    expect = {"missing mesh": ("arms.urdf", "mesh/@filename", "a mesh file"),
              "override link": ("arms.yaml", "collision.links.nolink", "a link of the robot"),
              "ignored link": ("arms.yaml", "collision.ignore_pairs[0]", "two links of the robot"),
              "srdf link": ("arms.srdf", "disable_collisions[1]", "links of the URDF")}[case]
    assert err.file.endswith(expect[0]) and expect[1] in err.key and expect[2] in err.expected
    assert err.line is not None
    assert ("nowhere.stl" if case == "missing mesh" else "nolink") in err.found


# ---- the paper robot: capsules along its links ---------------------------------------------------------------
@pytest.mark.parametrize("radius", [None, 0.05], ids=["default", "radius-option"])
def test_paper_robot_has_capsules_along_its_links(tmp_path, radius):
    doc = yaml.safe_load(PAPER.read_text())
    if radius is not None:
        doc["collision"] = {"capsule_radius_m": radius}
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    robot = load_robot(tmp_path / "h.yaml")
    geom = collision.robot_geometry(robot)
    ends = [tuple(map(float, j.offset_m)) for j in robot.joints if np.any(j.offset_m)]
    ends += [tuple(map(float, c.offset_m)) for c in robot.contacts]
    assert sorted(p.b_m for p in geom.primitives) == sorted(ends)
    assert all(p.a_m == (0.0, 0.0, 0.0) and p.radius_m == (radius or 0.03) for p in geom.primitives)
    assert {e.reason for e in geom.excluded} <= {"adjacent", "in contact at zero"}
