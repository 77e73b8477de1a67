"""Hostile input (issue 14): every file in tests/bad_inputs/, special files (FIFO, device,
directory, 50 MB), and seeded mutants of the shipped files get a clean answer: exit 2 and one
message line per error, each naming the file (and key and line where there is one), in the
project's words, never a traceback, a hang or exhausted memory."""

from __future__ import annotations

import copy
import math
import os
import random
import re
import shutil
import subprocess
import sys
import time
from decimal import Decimal
from pathlib import Path

import pytest
import yaml

from posture_opt.cli import main
from posture_opt.errors import InputError

from conftest import PROBLEMS, ROOT, SOLVERS

CORPUS = Path(__file__).parent / "bad_inputs"
CASES = yaml.safe_load((CORPUS / "cases.yaml").read_text())
PYDANTIC_WORDS = ("Input should be", "Field required", "Value error", "validation error", "pydantic",
                  "Extra inputs", "Traceback")


def validate_in_process(capsys, path):
    code = main(["validate", str(path)])
    out = capsys.readouterr()
    return code, out.out, out.err


def validate_isolated(path, timeout=30):
    """`posture-opt validate` in a subprocess with 1 GB of memory and a time limit."""
    def limit():  # pragma: no cover - runs in the child
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))

    proc = subprocess.run([sys.executable, "-m", "posture_opt", "validate", str(path)], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT, preexec_fn=limit if os.name == "posix" else None)
    return proc.returncode, proc.stdout, proc.stderr


def check_clean(err: str, name: str, errors: int = 1):
    """Exit-2 stderr: ``errors`` lines, each 'error: FILE[:LINE]: ...', no traceback or pydantic words."""
    lines = err.splitlines()
    assert len(lines) == errors, err
    for line in lines:
        assert line.startswith("error: ") and name in line, line
    for word in PYDANTIC_WORDS:
        assert word not in err, (word, err)


def test_every_corpus_file_has_a_case():
    files = {p.name for p in CORPUS.iterdir() if p.name != "cases.yaml"}
    assert files == set(CASES)
    assert all(p.stat().st_size < 10_000 for p in CORPUS.iterdir())  # small files


@pytest.mark.parametrize("name", sorted(CASES), ids=sorted(CASES))
def test_corpus_file(capsys, name):
    case = CASES[name]
    path = CORPUS / name
    code, out, err = validate_isolated(path) if case.get("isolate") else validate_in_process(capsys, path)
    assert code == 2 and out == "", (out, err)
    check_clean(err, name, case.get("errors", 1))
    first = err.splitlines()[0]
    if "key" in case:
        assert f"key '{case['key']}'" in first, first
    if "line" in case:
        assert f"{name}:{case['line']}:" in first, first
    for frag in case["expect"]:
        assert frag in err, (frag, err)


def test_four_errors_one_line_each_first_line_alone(capsys):
    _, _, err = validate_in_process(capsys, CORPUS / "four-errors.yaml")
    lines = err.splitlines()
    keys = [re.search(r"key '([^']+)'", line).group(1) for line in lines]
    assert keys == ["body_pose.design.Pz.upper", "contacts.r_sole.position_m", "contacts.r_palm.force_N[2]",
                    "constraints[1]"]
    assert all(re.match(r"error: \S+four-errors\.yaml:\d+: key ", line) for line in lines)
    with pytest.raises(InputError) as exc:
        from posture_opt.problem.build import load_problem

        load_problem(CORPUS / "four-errors.yaml")
    assert len(exc.value.all) == 4 and str(exc.value).splitlines()[0] == exc.value.message()


# ---- special files: refused by os.stat before any open (a FIFO would block a reader) -------------
def _fifo(tmp_path):
    p = tmp_path / "problem.yaml"
    os.mkfifo(p)
    return p


def _big(tmp_path):
    p = tmp_path / "big.yaml"
    with p.open("w") as fh:  # 50 MB of well-formed YAML: minutes for the parser
        fh.write("name: big\nlist: [")
        chunk = "1, " * 100_000
        for _ in range(50_000_000 // len(chunk) + 1):
            fh.write(chunk)
        fh.write("1]\n")
    assert p.stat().st_size > 50_000_000
    return p


SPECIAL = {
    "fifo": (_fifo, "a FIFO (named pipe)"),
    "dev-zero": (lambda tmp_path: Path("/dev/zero"), "a character device"),
    "directory": (lambda tmp_path: tmp_path, "a directory"),
    "50MB": (_big, "a file of at most 1,000,000 bytes (1 MB), found 50,"),
}


@pytest.mark.skipif(os.name != "posix", reason="FIFOs and /dev/zero")
@pytest.mark.parametrize("kind", list(SPECIAL), ids=list(SPECIAL))
def test_special_file(tmp_path, kind):
    make, fragment = SPECIAL[kind]
    path = make(tmp_path)
    t0 = time.monotonic()
    code, out, err = validate_isolated(path, timeout=20)
    assert code == 2 and out == ""
    check_clean(err, str(path))
    assert fragment in err, err
    assert time.monotonic() - t0 < 20


@pytest.mark.skipif(os.name != "posix", reason="FIFOs")
def test_problem_whose_robot_is_a_fifo(tmp_path):
    os.mkfifo(tmp_path / "robot.yaml")
    text = (CORPUS / "robot-missing.yaml").read_text().replace("robot: nowhere.yaml", "robot: robot.yaml")
    (tmp_path / "p.yaml").write_text(text)
    code, _, err = validate_isolated(tmp_path / "p.yaml", timeout=20)
    assert code == 2 and "p.yaml:3: key 'robot'" in err and "a FIFO (named pipe)" in err


# ---- numbers: 1e-8 is one, yes is not ------------------------------------------------------------
_EXP = re.compile(r"^[-+]?[0-9]+[eE][-+]?[0-9]+$")


class _ExpDumper(yaml.SafeDumper):
    """Dumps every float as digits and an exponent without a dot (0.15 -> 15e-2)."""


def _exp_form(x: float) -> str:
    if not math.isfinite(x):
        return yaml.SafeDumper.represent_float(yaml.SafeDumper(None), x).value
    sign, digits, exponent = Decimal(repr(x)).as_tuple()
    return ("-" if sign else "") + "".join(map(str, digits)) + f"e{exponent}"


_ExpDumper.add_implicit_resolver("tag:yaml.org,2002:float", _EXP, list("-+0123456789"))
_ExpDumper.add_representer(float, lambda d, x: d.represent_scalar("tag:yaml.org,2002:float", _exp_form(x)))

# robot files whose numbers this schema holds (a robot from a URDF takes them from the URDF: model/urdf.py)
ROBOTS = [p for p in sorted((PROBLEMS / "robots").glob("*.yaml")) if "urdf" not in yaml.safe_load(p.read_text())]
SHIPPED = sorted(PROBLEMS.glob("*.yaml")) + ROBOTS + sorted(SOLVERS.glob("*.yaml"))


def _spec_of(path):
    """The validated file model, without building the problem (no CasADi)."""
    from posture_opt.backends.registry import load_profile
    from posture_opt.config.problem_file import ProblemFile
    from posture_opt.config.robot_file import load_robot_file
    from posture_opt.config.validation import validate
    from posture_opt.config.yamlio import load_yaml

    if path.parent.name == "solvers":
        return load_profile(path).options
    if path.parent.name == "robots":
        return load_robot_file(path)[0]
    from posture_opt.problem.params import extract  # a problem's $parameters take their defaults first

    return validate(ProblemFile, extract(load_yaml(path))[0])


def _number_paths(data, prefix=()):
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _number_paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _number_paths(v, prefix + (i,))
    elif isinstance(data, (int, float)) and not isinstance(data, bool):
        yield prefix


def _copy_beside(src: Path, tmp_path: Path, text: str) -> Path:
    dst = tmp_path / src.relative_to(ROOT)
    dst.parent.mkdir(parents=True, exist_ok=True)
    if src.parent == PROBLEMS:  # keep the relative robot path working
        shutil.copytree(PROBLEMS / "robots", dst.parent / "robots", dirs_exist_ok=True)
    dst.write_text(text)
    return dst


@pytest.mark.parametrize("src", SHIPPED, ids=[p.name for p in SHIPPED])
def test_exponent_floats_are_numbers_in_every_field(tmp_path, src):
    data = yaml.safe_load(src.read_text())
    text = yaml.dump(data, Dumper=_ExpDumper, sort_keys=False)
    floats = [m for m in re.findall(r"(?<![\w.])-?\d+e-?\d+(?![\w.])", text)]
    assert floats or src.parent.name == "solvers" and "grid" not in src.name, text  # the form is really there
    assert _spec_of(_copy_beside(src, tmp_path, text)) == _spec_of(src)


@pytest.mark.parametrize("src", SHIPPED, ids=[p.name for p in SHIPPED])
def test_booleans_refused_in_every_number_field(tmp_path, src):
    data = yaml.safe_load(src.read_text())
    paths = list(_number_paths(data))
    assert paths
    for path in paths:
        if path[:2] == ("options", "ipopt") or path[0] == "params":  # IPOPT's own (ipopt/check.py); params.py's
            continue
        mutant = copy.deepcopy(data)
        node = mutant
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = True
        dst = _copy_beside(src, tmp_path, re.sub(r"\btrue\b", "yes", yaml.safe_dump(mutant, sort_keys=False)))
        with pytest.raises(InputError) as exc:
            _spec_of(dst)
        first = exc.value.all[0]
        assert first.found == "a boolean (yes)" and first.expected in ("a number", "an integer"), (path, str(exc.value))
        assert first.line is not None


# ---- seeded mutants of the shipped files: load, or InputError; nothing else -----------------------
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.])")
WORD = re.compile(r"(?<=[\s{,\[:])[A-Za-z_][A-Za-z0-9_]*(?=[\s,}\]])")
NUMBER_SUBS = ["1e300", "-1e300", "-1", "0", ".nan", ".inf", "yes", "no", "on", "1e-8", "1e999", "'0.5'",
               "[1, 2]", "{a: 1}", "~", "9" * 5000, "2020-13-45", "0x1F", "1_000", "!!binary x", "&x 1", "*nope"]
GARBAGE = list("{}[]:,&*!|>'\"\t%@`#-?") + ["\x00", "\xff", "\n  ", ": :", "- "]
KINDS = ["number", "number", "number", "word", "delete_line", "duplicate_line", "truncate", "swap_lines",
         "swap_lists", "garbage", "delete_key", "retype", "unknown_key", "resize_list", "swap_values"]


def _all_paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _all_paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _all_paths(v, prefix + (i,))


def mutate(text: str, rng: random.Random) -> tuple[str, str]:
    """One mutant of a YAML text: (what was done, the new text)."""
    kind = rng.choice(KINDS)
    lines = text.splitlines(keepends=True)
    if kind in ("number", "word"):
        spots = list((NUMBER if kind == "number" else WORD).finditer(text))
        m = rng.choice(spots)
        new = rng.choice(NUMBER_SUBS if kind == "number" else
                         ["42", "yes", "null", "[]", "{}", "x" * 200, "body", "r_palm", m.group() + "_"])
        return f"{kind} {m.group()!r}@{m.start()} -> {new[:20]!r}", text[:m.start()] + new + text[m.end():]
    if kind in ("delete_line", "duplicate_line"):
        i = rng.randrange(len(lines))
        new = lines[:i] + lines[i + 1:] if kind == "delete_line" else lines[:i + 1] + [lines[i]] + lines[i + 1:]
        return f"{kind} {i + 1}", "".join(new)
    if kind == "truncate":
        n = rng.randrange(len(text))
        return f"truncate at {n}", text[:n]
    if kind == "swap_lines":
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        new = list(lines)
        new[i], new[j] = new[j], new[i]
        return f"swap lines {i + 1} {j + 1}", "".join(new)
    if kind == "swap_lists":
        spots = list(re.finditer(r"\[[^\[\]\n]*\]", text))
        if len(spots) < 2:
            return "swap_lists (none)", text
        a, b = sorted(rng.sample(spots, 2), key=lambda m: m.start())
        return (f"swap lists @{a.start()} @{b.start()}",
                text[:a.start()] + b.group() + text[a.end():b.start()] + a.group() + text[b.end():])
    if kind == "garbage":
        n = rng.randrange(len(text))
        g = rng.choice(GARBAGE)
        return f"insert {g!r}@{n}", text[:n] + g + text[n:]
    data = yaml.safe_load(text)  # the rest change the data, then dump it
    paths = [p for p in _all_paths(data) if p]
    path = rng.choice(paths)
    parent, key = data, path[-1]
    for k in path[:-1]:
        parent = parent[k]
    if kind == "delete_key":
        del parent[key]
    elif kind == "retype":
        options = ["text", 7, 2.5, True, None, [1, 2, 3], {"a": 1}, [], {}]
        parent[key] = rng.choice([o for o in options if type(o) is not type(parent[key])])
    elif kind == "unknown_key":
        if isinstance(parent, dict):
            parent[f"surprise_{rng.randrange(100)}"] = 1
        else:
            parent.append("surprise")
    elif kind == "resize_list":
        v = parent[key]
        if isinstance(v, list) and v:
            if rng.random() < 0.5:
                v.pop(rng.randrange(len(v)))
            else:
                v.append(copy.deepcopy(v[0]))
        else:
            parent[key] = [v, v]
    elif kind == "swap_values":
        other = rng.choice(paths)
        if other[:len(path)] != path and path[:len(other)] != other:  # neither inside the other
            op = data
            for k in other[:-1]:
                op = op[k]
            parent[key], op[other[-1]] = op[other[-1]], parent[key]
    return f"{kind} {'.'.join(map(str, path))}", yaml.safe_dump(data, sort_keys=False)


N_MUTANTS = 250


def test_seeded_mutants_load_or_raise_input_error(tmp_path):
    from posture_opt.backends.registry import load_profile
    from posture_opt.problem.build import load_problem

    rng = random.Random(0)
    shutil.copytree(PROBLEMS, tmp_path / "problems")
    shutil.copytree(SOLVERS, tmp_path / "solvers")
    robot = PROBLEMS / "robots" / "humanoid18.yaml"
    # a loaded problem costs ~0.1 s of CasADi, a profile ~1 ms: profiles weigh double to stay fast
    sources = sorted(PROBLEMS.glob("*.yaml")) + [robot] * 4 + sorted(SOLVERS.glob("*.yaml")) * 2
    crashes, outcomes = [], {"load": 0, "InputError": 0}
    t0 = time.process_time()  # CPU time: what the parser spends, whatever the load
    for i in range(N_MUTANTS):
        src = rng.choice(sources)
        rel = src.relative_to(ROOT)
        original = src.read_text()
        what, text = mutate(original, rng)
        target = tmp_path / rel
        target.write_bytes(text.encode("utf-8", "surrogateescape"))
        try:
            if rel.parts[0] == "solvers":
                load_profile(target)
            else:  # a robot mutant through the problem that uses it
                load_problem(tmp_path / "problems" / "paper-initial.yaml" if src == robot else target)
            outcomes["load"] += 1
        except InputError as exc:
            outcomes["InputError"] += 1
            msg = str(exc)
            bad = [w for w in PYDANTIC_WORDS if w in msg]
            if bad or not all(line.startswith(("error: ", str(exc.file))) for line in msg.splitlines()):
                crashes.append((i, str(rel), what, f"unclean message: {msg[:300]}"))
        except Exception as exc:  # noqa: BLE001 - what the test is for
            crashes.append((i, str(rel), what, f"{type(exc).__name__}: {str(exc)[:200]}"))
        finally:
            target.write_text(original)
    assert not crashes, "\n".join(map(str, crashes))
    assert outcomes["load"] > 20 and outcomes["InputError"] > 100, outcomes  # the mutants do both
    assert time.process_time() - t0 < 60  # about 10 s of CPU


# ---- solve without a feasible posture, in text ----------------------------------------------------
def test_solve_text_without_feasible_posture_exits_3(capsys, tmp_path):
    profile = (SOLVERS / "ga-tuned.yaml").read_text()
    profile = profile.replace("population: 60", "population: 10").replace("generations: 150", "generations: 2")
    (tmp_path / "ga.yaml").write_text(profile)
    problem = (PROBLEMS / "paper-case1.yaml").read_text()
    far = problem.replace("Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}",
                          "Px: {lower: -0.60, upper: -0.50, unit: m, initial: -0.55}")
    assert far != problem
    far = far.replace("robot: robots/humanoid18.yaml", f"robot: {PROBLEMS / 'robots' / 'humanoid18.yaml'}")
    (tmp_path / "far.yaml").write_text(far)
    code = main(["solve", str(tmp_path / "far.yaml"), "--solver", str(tmp_path / "ga.yaml")])
    out = capsys.readouterr().out
    assert code == 3
    assert ": infeasible" in out and "objective rate_of_remaining_torque (maximize): none" in out
