"""The 3D views' cost per answer (issue 20, item 5): the still strip (front, side, three-quarter,
plotting/scene3d.py) and the offline page (plotting/scene_html.py) of the committed IPOPT answers
of reports/g1-push/fixed (the G1's 35 visual meshes) and reports/paper/case1 (the paper robot's
capsules), at several triangle budgets per link (``max_faces``).

Measured, best of ``--repeat`` in one process (the meshes' read and decimation cached after the
first, which is timed apart): the CPU time of the scene, of the strip drawn and written as PNG
(dpi 110), and of the page (a viser server on 127.0.0.1 started, the scene sent, recorded and
serialized, the server stopped); the PNG's and the page's sizes. The page's time is wall time:
its server runs in threads.
Run: ``python benchmarks/bench_views3d.py [--repeat 3] [--out reports/bench/views3d.md]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import posture_opt as po
from posture_opt.model.scene import problem_scene
from posture_opt.plotting import meshes, scene3d, scene_html

ROOT = Path(__file__).resolve().parents[1]
CASES = {"G1 (g1-push-fixed, visual meshes)": ("g1-push-fixed.yaml", "g1-push/fixed"),
         "paper robot (paper-case1, capsules)": ("paper-case1.yaml", "paper/case1")}


def answer(problem_file: str, report: str):
    problem = po.load_problem(ROOT / "problems" / problem_file)
    doc = json.loads((ROOT / "reports" / report / "results.json").read_text())
    r = next(r for r in doc["results"] if r["solver"] == "ipopt")
    return problem, problem.design_from_file_units([r["design"][v.report_name] for v in problem.design])


def best(fn, repeat: int, clock=time.process_time):
    times, out = [], None
    for _ in range(repeat):
        t = clock()
        out = fn()
        times.append(clock() - t)
    return min(times), out


def measure(problem, design, max_faces: int, repeat: int, folder: Path) -> dict:
    t_scene, scene = best(lambda: problem_scene(problem, design), repeat)
    t = time.process_time()
    n_faces = sum(len(meshes.shape_triangles(b.shape, max_faces)[1]) for b in scene.bodies)
    t_read = time.process_time() - t
    t_png, paths = best(lambda: scene3d.write_views(scene, folder, f"s{max_faces}", max_faces=max_faces), repeat)
    t_html, page = best(lambda: scene_html.write_html(scene, folder / f"s{max_faces}.html", max_faces=max_faces),
                        repeat, clock=time.perf_counter)
    return {"faces": n_faces, "read_s": t_read, "scene_s": t_scene, "png_s": t_png,
            "png_kB": paths["combined"].stat().st_size / 1e3, "html_s": t_html, "html_MB": page.stat().st_size / 1e6}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--faces", default="1000,2000,4000")
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "views3d.md"))
    args = ap.parse_args()
    load = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, (problem_file, report) in CASES.items():
            problem, design = answer(problem_file, report)
            for max_faces in (int(f) for f in args.faces.split(",")):
                m = measure(problem, design, max_faces, args.repeat, Path(tmp))
                rows.append((label, max_faces, m))
                print(label, max_faces, m, flush=True)
    lines = ["# 3D views: cost per answer (benchmarks/bench_views3d.py)", "",
             f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, load "
             f"{load[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; best of {args.repeat}. "
             "CPU seconds except the page (wall: its server runs in threads). read: the meshes' first read and "
             "decimation (cached after it); strip: the three views drawn and written as one PNG (dpi 110); "
             "page: the self-contained HTML (viser).", "",
             "| robot | max_faces / link | triangles | read [s] | scene [s] | strip [s] | strip PNG [kB] | page [s] "
             "| page [MB] |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for label, max_faces, m in rows:
        lines.append(f"| {label} | {max_faces} | {m['faces']:,} | {m['read_s']:.2f} | {m['scene_s']:.3f} | "
                     f"{m['png_s']:.2f} | {m['png_kB']:.0f} | {m['html_s']:.2f} | {m['html_MB']:.2f} |")
    lines += ["", "Defaults: 2,000 triangles a link in the strip and the page (plotting/meshes.py and "
              "plotting/scene_html.py MAX_FACES). The page's 0.8 MB floor is viser's client, in every page; the "
              "paper robot's capsules are under every budget."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
