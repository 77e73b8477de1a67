"""Parameters, the Python API and sweeps on Dask (issue 12).

- a parameter change re-uses the compiled NLP (compiles counted) and answers as a problem file
  written with that value does, to 1e-9;
- ``sweep`` over 2 x 10 values gives the answers of 20 separate solves;
- ``--resume`` after SIGINT solves no finished point again;
- ``--scheduler`` runs on a ``distributed.LocalCluster`` started here, at its address.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import posture_opt as po
from posture_opt.backends.ipopt import nlp
from posture_opt.errors import InputError

from conftest import PROBLEMS

PALM = "position_m: [0.5164213562, {y}, 0.7085786438]"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """paper-case1 with the palms' x and z as parameters, and a quick IPOPT profile (2 uniform starts)."""
    import shutil

    folder = tmp_path_factory.mktemp("sweep")
    shutil.copytree(PROBLEMS / "robots", folder / "robots")
    text = (PROBLEMS / "paper-case1.yaml").read_text()
    for y in ("-0.20", "0.20"):
        old = PALM.format(y=y)
        assert old in text
        text = text.replace(old, f"position_m: [$box_x_m, {y}, $box_z_m]")
    text = text.replace("\nbody_pose:", "\nparams: {box_x_m: 0.5164213562, box_z_m: 0.7085786438}\n\nbody_pose:", 1)
    (folder / "box.yaml").write_text(text)
    prof = (folder / "quick.yaml")
    prof.write_text("name: quick\nbackend: ipopt\noptions: {n_starts: 2}\n")
    return {"folder": folder, "problem": folder / "box.yaml", "profile": prof, "text": text}


def written_with(files, x, z):
    """The problem file written with the values themselves (no parameters)."""
    path = files["folder"] / f"box-{x:.4f}-{z:.4f}.yaml"
    text = files["text"].replace("$box_x_m", repr(x)).replace("$box_z_m", repr(z))
    path.write_text(text.replace("params: {box_x_m: 0.5164213562, box_z_m: 0.7085786438}\n", ""))
    return path


def test_public_api_end_to_end():
    """Only the public API: load, solve with each shipped profile by name, read the Result."""
    problem = po.load_problem(PROBLEMS / "paper-case1.yaml")
    for name in ("ipopt", "ga-tuned", "grid-coarse"):
        r = po.solve(problem, name, seed=0)
        assert r.status in po.STATUSES and r.found, (name, r.message)
        assert set(r.design_file_units) == {"Px", "Pz", "Ry_deg"} and r.violations["torque_limits"] <= 1e-8
        doc = r.to_json()
        assert doc["objective"]["value"] == r.objective_value and doc["seed"] == 0
    ev = po.evaluate(problem, {"Px": 0.05, "Pz": 0.7, "Ry": -5.0})
    assert ev["feasible"] and ev["ik_ok"] and len(ev["joints"]) == 18
    assert "sga-paper" in po.shipped_profiles() and "grid" in po.shipped_profiles()


def test_from_dict_has_the_files_messages(problem_copy):
    import yaml

    path = problem_copy / "paper-case1.yaml"
    data = yaml.safe_load(path.read_text())
    good = po.problem_from_dict(data, base_dir=problem_copy)
    assert good.evaluate(good.initial_design)["objective"][0] == po.load_problem(path).evaluate(
        good.initial_design)["objective"][0]
    data["body_pose"]["design"]["Px"]["lower"] = 0.5  # above its upper bound
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(InputError) as from_file:
        po.load_problem(path)
    with pytest.raises(InputError) as from_dict:
        po.problem_from_dict(data, base_dir=problem_copy)
    a, b = from_file.value, from_dict.value
    assert (a.key, a.expected, a.found) == (b.key, b.expected, b.found) and "<problem dict>" in b.file


def test_bad_params_are_input_errors(files, tmp_path):
    text = files["text"]
    for bad, fragment in ((text.replace("$box_z_m]", "$nope]", 1), "nope"),
                          (text.replace("euler_xyz_deg: [0, -90, 0]", "euler_xyz_deg: [0, $box_z_m, 0]", 1),
                           "may stand only"),
                          (text.replace("box_x_m: 0.5164213562", "box_x_m: yes"), "finite number")):
        path = tmp_path / "bad.yaml"
        path.write_text(bad)
        with pytest.raises(InputError, match=fragment):
            po.load_problem(path)
    p = po.load_problem(files["problem"])
    with pytest.raises(InputError, match="box_y"):
        p.with_params(box_y=1.0)
    with pytest.raises(InputError, match="finite"):
        p.with_params(box_x_m=float("nan"))


def test_param_change_reuses_the_nlp_and_matches_a_written_file(files, monkeypatch):
    compiles = []
    real = nlp.compile_nlp
    monkeypatch.setattr(nlp, "compile_nlp", lambda *a, **k: compiles.append(a[0]) or real(*a, **k))
    base = po.load_problem(files["problem"])
    prof = po.load_profile(files["profile"])
    values = [(0.50, 0.70), (0.53, 0.72), (0.48, 0.69)]
    for x, z in values:
        r = po.solve(base.with_params(box_x_m=x, box_z_m=z), prof, seed=3)
        ref = po.solve(po.load_problem(written_with(files, x, z)), prof, seed=3)
        assert r.status == ref.status == "optimal", (r.message, ref.message)
        assert r.objective_value == pytest.approx(ref.objective_value, abs=1e-9, rel=1e-9)
        np.testing.assert_allclose(r.design, ref.design, atol=1e-7)
    assert compiles.count("posture_nlp") == 1 + len(values)  # the parametrized NLP once, each written file once


def _rows(folder):
    return {int(f.stem): json.loads(f.read_text()) for f in (folder / "points").glob("*.json")}


def test_sweep_equals_separate_solves(files, tmp_path):
    from posture_opt.study.sweep_run import parse_param, run_sweep

    params = [parse_param("box_x_m=0.50:0.53:2"), parse_param("box_z_m=0.66:0.75:10")]
    done = run_sweep(files["problem"], files["profile"], params, tmp_path / "s", seed=1, workers=2)
    assert len(done) == 20 and (tmp_path / "s" / "results.csv").read_text().count("\n") == 21
    base = po.load_problem(files["problem"])
    prof = po.load_profile(files["profile"])
    for k, row in done.items():
        r = po.solve(base.with_params(**row["values"]), prof, seed=1)
        assert row["status"] == r.status
        if r.objective_value is not None:
            assert row["objective"] == pytest.approx(r.objective_value, abs=1e-9, rel=1e-9), k


def test_resume_after_sigint_redoes_no_finished_point(files, tmp_path):
    out = tmp_path / "r"
    args = [sys.executable, "-m", "posture_opt.cli", "sweep", str(files["problem"]), "--solver", str(files["profile"]),
            "--param", "box_x_m=0.49:0.53:4", "--param", "box_z_m=0.66:0.75:8", "--out", str(out), "--workers", "1"]
    env = os.environ | {"MPLBACKEND": "Agg"}
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    t0 = time.time()
    while time.time() - t0 < 120 and len(list(out.glob("points/*.json"))) < 3:
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    code = proc.wait(60)
    assert code == 130, proc.stderr.read().decode()[-2000:]
    before = {f.name: f.stat().st_mtime_ns for f in (out / "points").glob("*.json")}
    assert 3 <= len(before) < 32
    again = subprocess.run(args + ["--resume"], capture_output=True, env=env, timeout=300)
    assert again.returncode == 0, again.stderr.decode()[-2000:]
    after = {f.name: f.stat().st_mtime_ns for f in (out / "points").glob("*.json")}
    assert len(after) == 32 and all(after[n] == t for n, t in before.items())
    # without --resume the finished sweep is refused, not overwritten
    refused = subprocess.run(args, capture_output=True, env=os.environ | {"MPLBACKEND": "Agg"}, timeout=120)
    assert refused.returncode == 2 and b"--resume" in refused.stderr


def test_scheduler_address(files, tmp_path):
    from distributed import LocalCluster

    from posture_opt.study.sweep_run import parse_param, run_sweep

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        done = run_sweep(files["problem"], files["profile"], [parse_param("box_z_m=0.68,0.72")], tmp_path / "c",
                         seed=0, scheduler=cluster.scheduler_address)
    assert sorted(done) == [0, 1] and all(r["status"] == "optimal" for r in done.values())


def test_sweep_cli_bad_input(files, tmp_path, capsys):
    from posture_opt.cli import main

    for param, fragment in (("nope=0:1:3", "nope"), ("box_x_m=0:1:x", "START:STOP:N"), ("box_x_m", "NAME=")):
        code = main(["sweep", str(files["problem"]), "--solver", str(files["profile"]), "--param", param,
                     "--out", str(tmp_path / "bad")])
        err = capsys.readouterr().err
        assert code == 2 and fragment in err and "Traceback" not in err
