"""The collision geometry (issue 20): how tight the fitted primitives are, what the fit costs, and
what a batch of distances costs.

    python benchmarks/bench_collision_fit.py [--out reports/bench/collision-fit.md] [--configs 200] [--reps 3]

Robots: the Unitree G1 of problems/robots/g1.yaml (its URDF's collision meshes fitted by capsules,
model/collision_fit.py) and the paper robot problems/robots/humanoid18.yaml (capsules along its
links, radius 0.03 m).

Per mesh link of the G1: the primitives' count; containment, the largest distance of a mesh point
(its vertices and 20,000 points sampled on its surface) outside the primitives (negative: every
point inside, by at least that much); the reach, how far the primitives' surface lies from the mesh
(points on each capsule's surface outside the link's other capsules, their distance to the mesh:
the mean and the largest, the one-sided Hausdorff distance); the summed primitive volume over the
mesh's convex hull volume.

Distances at --configs random configurations (joint angles uniform within the limits): for every
checked pair whose meshes are within 0.1 m (coal's distance between the convex hulls, below the
mesh distance, picks them), coal's mesh distance (Pinocchio's GeometryModel, tests/collision_oracle.py)
minus the primitives' (model/collision_eval.py): the conservativeness, mean, median, 95th percentile
and largest; never negative beyond round-off (the containment), and counted: pairs whose primitives
overlap while the meshes do not (false alarms).

Times, CPU time of the process (the machine is shared; every step is one thread), best of --reps
after a warm-up: the fit of every mesh from scratch (cold: no cache) and the
whole geometry with the cache filled (robot_geometry: URDF, cache reads, pairs and the zero-posture
test); one batch of 1000 postures through numpy (body frames and every primitive pair) and through
the CasADi Function (collision_distances, map over the batch; its build time apart).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from posture_opt.model import collision, collision_eval, collision_fit, collision_urdf  # noqa: E402
from posture_opt.model.loading import load_robot  # noqa: E402

NEAR_M = 0.1
BATCH = 1000


def best_of(reps: int, fn) -> float:
    fn()
    return min(_timed(fn) for _ in range(reps))


def _timed(fn) -> float:
    """The CPU time of this process [s]: the machine is shared, and every step here is one thread."""
    t = time.process_time()
    fn()
    return time.process_time() - t


def random_q(robot, rng, n):
    lo = np.array([j.limits_rad[0] if j.limits_rad else -np.pi for j in robot.joints])
    hi = np.array([j.limits_rad[1] if j.limits_rad else np.pi for j in robot.joints])
    return rng.uniform(lo, hi, (n, robot.n_joints))


# ---- per mesh link -----------------------------------------------------------------------------------
def surface_points(fits, n_dir: int = 96, n_along: int = 9) -> np.ndarray:
    """Points on the union's surface: on each capsule's surface and outside the others."""
    D = collision_fit.directions(n_dir)
    pts = []
    for f in fits:
        a, b = np.array(f.a_m), np.array(f.b_m)
        centres = a + np.linspace(0, 1, n_along)[:, None] * (b - a)
        P = (centres[:, None, :] + f.radius_m * D[None]).reshape(-1, 3)
        pts.append(P[collision_fit.segment_distances(P, a, b) >= f.radius_m - 1e-12])
    P = np.vstack(pts)
    inside = [collision_fit.segment_distances(P, np.array(f.a_m), np.array(f.b_m)) < f.radius_m - 1e-9 for f in fits]
    return P[~np.any(inside, axis=0)]


def mesh_row(path: Path) -> dict:
    import trimesh

    mesh, fits = collision_fit.read_mesh(path), collision_fit.mesh_primitives(path)
    samples, _ = trimesh.sample.sample_surface(mesh, 20_000, seed=1)
    points = np.vstack([samples, mesh.vertices])
    outside = np.min([collision_fit.segment_distances(points, np.array(f.a_m), np.array(f.b_m)) - f.radius_m
                      for f in fits], axis=0).max()
    S = surface_points(fits)
    _, reach, _ = trimesh.proximity.closest_point(mesh, S)
    return {"mesh": path.name, "n": len(fits), "outside_um": 1e6 * outside, "reach_mean_mm": 1e3 * reach.mean(),
            "reach_max_mm": 1e3 * reach.max(), "volume": collision_fit.total_volume(fits) / mesh.convex_hull.volume}


def mesh_paths(robot) -> list[Path]:
    return sorted({c.mesh_path for c in collision_urdf.read_collisions(robot.urdf_path) if c.kind == "mesh"})


# ---- distances against coal --------------------------------------------------------------------------------
def conservativeness(robot, geom, n: int) -> dict:
    from collision_oracle import CoalOracle

    oracle, rng = CoalOracle(robot), np.random.default_rng(0)
    q = random_q(robot, rng, n)
    ours = collision_eval.link_distances_np(geom, collision_eval.body_transforms_np(
        robot, geom.bodies, np.zeros((n, 6)), q))
    gaps, false_alarms, worst_pair = [], 0, {}
    for k in range(n):
        hull = oracle.distances(np.zeros(6), q[k], geom.pairs, "hull")
        for m in np.flatnonzero(hull <= NEAR_M):
            mesh = oracle.link_distance(geom.pairs[m], "mesh")
            if mesh > 0:
                gaps.append(mesh - ours[k, m])
                false_alarms += ours[k, m] < 0
                worst_pair[geom.pairs[m]] = max(worst_pair.get(geom.pairs[m], -np.inf), gaps[-1])
    g = np.array(gaps)
    return {"n": len(g), "mean": g.mean(), "median": np.median(g), "p95": np.percentile(g, 95), "max": g.max(),
            "min": g.min(), "false_alarms": false_alarms,
            "worst_pairs": sorted(worst_pair.items(), key=lambda kv: -kv[1])[:8]}


# ---- times ------------------------------------------------------------------------------------------------
def fit_times(robot, reps: int) -> dict:
    paths = mesh_paths(robot)
    with tempfile.TemporaryDirectory() as tmp:
        os.environ[collision_fit.CACHE_ENV] = tmp
        cold = min(_timed(lambda: [collision_fit.mesh_primitives(p, use_cache=False) for p in paths])
                   for _ in range(reps))
        cached = best_of(reps, lambda: collision.robot_geometry(robot))
        del os.environ[collision_fit.CACHE_ENV]
    return {"meshes": len(paths), "cold_s": cold, "cached_s": cached}


def eval_times(robot, geom, reps: int) -> dict:
    rng = np.random.default_rng(1)
    q = random_q(robot, rng, BATCH)
    pose = np.column_stack([rng.uniform(-0.2, 0.2, (BATCH, 3)), rng.uniform(-0.3, 0.3, (BATCH, 3))])

    def numpy_batch():
        collision_eval.self_distances_np(geom, collision_eval.body_transforms_np(robot, geom.bodies, pose, q))

    t = time.process_time()
    f = collision_eval.distance_function(robot, geom)
    build = time.process_time() - t
    fmap = f.map(BATCH)
    return {"numpy_us": 1e6 * best_of(reps, numpy_batch) / BATCH, "casadi_build_s": build,
            "casadi_us": 1e6 * best_of(reps, lambda: fmap(pose.T, q.T)) / BATCH, "nodes": f.n_nodes()}


# ---- the report ------------------------------------------------------------------------------------------
def geometry_lines(name, geom) -> list[str]:
    reasons = {}
    for e in geom.excluded:
        reasons[e.reason] = reasons.get(e.reason, 0) + 1
    zero = ", ".join(f"{a}-{b} ({1e3 * e.distance_m:.1f} mm)" for e in geom.excluded if e.reason == "in contact at zero"
                     for a, b in [e.links])
    return [f"**{name}**: {len(geom.primitives)} primitives ({sum(p.is_sphere for p in geom.primitives)} spheres) on "
            f"{len(geom.links)} links; {len(geom.pairs)} link pairs checked ({len(geom.pair_i)} primitive pairs); "
            f"excluded: {', '.join(f'{v} {k}' for k, v in sorted(reasons.items()))}.", "",
            f"In contact at the zero posture (excluded): {zero or 'none'}.", ""]


def report(args, load, g1, paper) -> str:
    robot, geom, rows, cons, fits, ev = g1
    lines = ["# Collision geometry: fit and distances (issue 20)", "",
             f"`python benchmarks/bench_collision_fit.py --configs {args.configs} --reps {args.reps}` on "
             f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, load average {load:.2f} at the "
             "start. Method, tolerance and the meaning of each column: the benchmark's docstring and "
             "posture_opt/model/collision_fit.py's.", ""]
    lines += geometry_lines("G1", geom)
    lines += ["| mesh | primitives | containment: worst point outside [um] | reach mean [mm] | reach max [mm] "
              "| volume / hull volume |", "|---|---:|---:|---:|---:|---:|"]
    lines += [f"| {r['mesh']} | {r['n']} | {r['outside_um']:.3g} | {r['reach_mean_mm']:.1f} | "
              f"{r['reach_max_mm']:.1f} | {r['volume']:.2f} |" for r in rows]
    lines += ["", f"Distances at {args.configs} random configurations, {cons['n']} pair distances within "
              f"{NEAR_M:g} m, coal mesh distance - primitive distance [mm]: mean {1e3 * cons['mean']:.1f}, median "
              f"{1e3 * cons['median']:.1f}, 95th percentile {1e3 * cons['p95']:.1f}, largest {1e3 * cons['max']:.1f}, "
              f"smallest {1e3 * cons['min']:.4f} (>= 0: never closer than the meshes); false alarms (primitives "
              f"overlapping, meshes apart) {cons['false_alarms']} of {cons['n']}.", "",
              "Most conservative pairs (largest mesh - primitive distance) [mm]: "
              + ", ".join(f"{a}-{b} {1e3 * v:.1f}" for (a, b), v in cons["worst_pairs"]) + ".", ""]
    lines += [f"Fit (CPU time): {fits['meshes']} meshes from scratch {fits['cold_s']:.1f} s; the whole geometry from "
              f"the cache {1e3 * fits['cached_s']:.0f} ms.", ""]
    p_robot, p_geom, p_ev = paper
    lines += geometry_lines("Paper robot (humanoid18, capsules of 0.03 m)", p_geom)
    lines += ["| robot | primitive pairs | numpy, per posture [us] | CasADi map, per posture [us] | "
              "CasADi build [s] | SX nodes |", "|---|---:|---:|---:|---:|---:|"]
    for name, g, e in (("G1", geom, ev), ("paper", p_geom, p_ev)):
        lines.append(f"| {name} | {len(g.pair_i)} | {e['numpy_us']:.0f} | {e['casadi_us']:.0f} | "
                     f"{e['casadi_build_s']:.2f} | {e['nodes']} |")
    lines += ["", f"Batches of {BATCH} postures (body frames and every primitive pair's signed distance; numpy in "
              f"blocks of {collision_eval.BLOCK} postures), CPU time, best of {args.reps}."]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "collision-fit.md"))
    ap.add_argument("--configs", type=int, default=200)
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args()
    load = os.getloadavg()[0]
    robot = load_robot(ROOT / "problems" / "robots" / "g1.yaml")
    fits = fit_times(robot, args.reps)
    geom = collision.robot_geometry(robot)
    g1 = (robot, geom, [mesh_row(p) for p in mesh_paths(robot)], conservativeness(robot, geom, args.configs), fits,
          eval_times(robot, geom, args.reps))
    p_robot = load_robot(ROOT / "problems" / "robots" / "humanoid18.yaml")
    p_geom = collision.robot_geometry(p_robot)
    text = report(args, load, g1, (p_robot, p_geom, eval_times(p_robot, p_geom, args.reps)))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
