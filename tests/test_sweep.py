"""Design sweeps on Dask: spec checks, a small sweep on a 2-worker local cluster with an
infeasible point, and kill-and-resume (every point stored exactly once)."""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from vsa_embody.app.scenario import optimizer_options, problem_from_settings
from vsa_embody.app.sweep import SweepStore, load_spec, run_sweep, spec_from_dict
from vsa_embody.errors import ProblemError
from vsa_embody.search.methods import minimize

#: Short, loose settings: each point is two optimisations of ~16 simulations of 2-3 s.
FAST = {"horizon": 2.0, "rtol": 1e-6, "atol": 1e-9, "grid_points": 5, "xatol": 1e-4}


def _toml(base: dict, axes: dict, **top) -> str:
    def value(v):
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    lines = [f"{k} = {value(v)}" for k, v in top.items()]
    lines += ["[base]"] + [f"{k} = {value(v)}" for k, v in base.items()]
    lines += ["[axes]"] + [f'"{k}" = {value(v)}' for k, v in axes.items()]
    return "\n".join(lines) + "\n"


# --- the spec ------------------------------------------------------------------------

def test_axes_expand_to_the_grid_first_axis_slowest():
    spec = spec_from_dict({"base": {"design": "antagonistic-quadratic"},
                           "axes": {"spring_constant": {"geomspace": [0.1, 0.4, 3]},
                                    "mass": {"linspace": [1.0, 2.0, 2]},
                                    "gamma": [1, 3]}})
    assert spec.shape == (3, 2, 2) and spec.size == 12
    pts = spec.points()
    assert [round(p.values["spring_constant"], 12) for p in pts[::4]] == [0.1, 0.2, 0.4]
    assert spec.axes[0].log and not spec.axes[1].log
    assert pts[1].values == {"spring_constant": 0.1, "mass": 1.0, "gamma": 3.0}
    assert pts[1].settings["design_params"] == {"spring_constant": 0.1}
    assert pts[1].settings["method"] == "minimize"  # the sweep's default optimiser
    assert len({p.key for p in pts}) == 12
    # the design's W follows the axis: W = diag(2 m, m / (8 a^2)) with m = 0.5
    w = problem_from_settings(pts[0].settings).metric
    assert w == pytest.approx((1.0, 0.0, 0.5 / (8 * 0.1 ** 2)))


def test_extending_an_axis_keeps_the_keys_of_the_points_it_had():
    small = spec_from_dict({"base": FAST, "axes": {"gamma": [2.0, 3.0], "mass": [1.0]}})
    large = spec_from_dict({"base": FAST, "axes": {"gamma": [2.0, 3.0, 4.0], "mass": [1.0]}})
    other = spec_from_dict({"base": {**FAST, "horizon": 3.0},
                            "axes": {"gamma": [2.0, 3.0], "mass": [1.0]}})
    keys = {p.key for p in small.points()}
    assert keys < {p.key for p in large.points()}
    assert not keys & {p.key for p in other.points()}  # a changed base setting: new points


def test_polynomial_coefficient_axis():
    spec = spec_from_dict({"base": {"coefficients": [0.0, -1.0, 0.0, -0.2], "x1_0": 1.0},
                           "axes": {"coefficients.3": [-0.2, -0.1]}})
    p = spec.points()[1]
    assert p.settings["coefficients"] == [0.0, -1.0, 0.0, -0.1]
    assert problem_from_settings(p.settings).motion.coefficients[3] == -0.1


@pytest.mark.parametrize("data, message", [
    ({"axes": {"spring_constant": [0.1]}}, "unknown axis 'spring_constant'"),
    ({"axes": {"mass": [1.0, 0.0]}}, "axis 'mass' = 0"),
    ({"axes": {"mass": [1.0, 1.0]}}, "repeats a value"),
    ({"axes": {"mass": {"linspace": [1, 2]}}}, "linspace takes [start, stop, num]"),
    ({"axes": {"mass": {"geomspace": [0, 2, 3]}}}, "positive start"),
    ({"axes": {"bandwidth": [10.0, 30.0]}}, "set motor_work = true"),
    ({"axes": {}}, "no [axes]"),
    ({"axes": {"mass": [1.0]}, "workers": 0}, "workers in"),
    ({"axes": {"mass": [1.0]}, "colour": 1}, "unknown key 'colour'"),
    ({"axes": {"mass": [1.0]}, "base": {"fixed_stiffness": True}}, "fixed_stiffness"),
    ({"axes": {"mass": [1.0]}, "base": {"mas": 1.0}}, "unknown key 'mas'"),
    ({"axes": {"mass": [1.0]}, "base": {"engine": "warp"}}, "unknown engine 'warp'"),
    ({"axes": {"mass": [1.0]}, "base": {"metric": [1, 0, 4]}, "motor_work": True},
     "needs a design"),
])
def test_bad_specs_are_one_line_errors(data, message):
    with pytest.raises(ProblemError) as exc:
        spec_from_dict(data)
    assert message in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.subprocess
def test_cli_bad_spec_exit_2(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(_toml({}, {"mass": [1.0, -1.0]}))
    p = subprocess.run([sys.executable, "-m", "vsa_embody", "sweep", str(f)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "axis 'mass' = -1" in p.stderr
    assert "Traceback" not in p.stderr


# --- a small sweep on a 2-worker local cluster ----------------------------------------

@pytest.mark.slow
@pytest.mark.subprocess
def test_small_sweep_with_an_infeasible_point(tmp_path, built_default):
    """gamma = 0 and x1° = 0 give phi(x1°) = 0: no x3° has a positive stiffness."""
    spec = spec_from_dict({"base": FAST, "axes": {"gamma": [0.0, 3.0], "x1_0": [-1.0, 0.0]},
                           "out": str(tmp_path / "out"), "workers": 2})
    res = run_sweep(spec, progress=False, log=None)
    assert res.workers == 2 and res.computed == 4 and res.failed == 0
    assert res.counts == {"ok": 3, "infeasible": 1}
    table = pq.read_table(tmp_path / "out" / "results.parquet")
    rows = {(r["gamma"], r["x1_0"]): r for r in table.to_pylist()}
    bad = rows[(0.0, 0.0)]
    assert bad["status"] == "infeasible"
    assert bad["reason"].startswith("variable stiffness: phi(x1_0) = 0 at x1_0 = 0.0")
    assert math.isnan(bad["J"])
    for key, r in rows.items():
        if key != (0.0, 0.0):
            assert r["status"] == "ok" and r["reason"] == ""
            assert r["saving"] == pytest.approx(1 - r["J"] / r["J_fixed"])
            assert r["x4_0"] > 0 and r["evaluations"] > 5
    # the worker's optimum is minimize's on the same settings
    p = next(q for q in spec.points() if q.values == {"gamma": 3.0, "x1_0": -1.0})
    direct = minimize(problem_from_settings(p.settings),
                      **{k: v for k, v in optimizer_options(p.settings).items()})
    assert rows[(3.0, -1.0)]["J"] == pytest.approx(direct.J, rel=1e-12)
    assert rows[(3.0, -1.0)]["x3_0"] == pytest.approx(direct.x3_0, rel=1e-12)
    # units and descriptions travel with the Parquet table
    meta = table.schema.field("J_fixed").metadata
    assert b"fixed stiffness" in meta[b"description"]
    assert table.schema.field("x3_0").metadata[b"unit"] == b"m"
    csv_lines = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 5 and csv_lines[0].startswith('"index","key","gamma","x1_0"')
    # a rerun computes nothing and starts no cluster
    again = run_sweep(spec, progress=False, log=None)
    assert again.skipped == 4 and again.computed == 0 and again.workers == 0


@pytest.mark.slow
@pytest.mark.subprocess
def test_kill_and_resume_stores_every_point_exactly_once(tmp_path, built_default):
    spec_file = tmp_path / "spec.toml"
    out = tmp_path / "out"
    spec_file.write_text(_toml({**FAST, "horizon": 3.0},
                               {"x1_0": {"linspace": [-2.0, -1.0, 5]}, "gamma": [2.0, 3.0]},
                               out=str(out), workers=2, chunk=1))
    proc = subprocess.Popen([sys.executable, "-m", "vsa_embody", "sweep", str(spec_file),
                             "--no-plots", "--no-dashboard"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    points = out / "points"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(SweepStore(out).files()) < 2:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    stored_before = {json.loads(f.read_text())[0]["key"] for f in SweepStore(out).files()}
    assert 2 <= len(stored_before) < 10
    assert not [f for f in points.iterdir() if f.name.startswith(".")]  # no temporaries
    # the merged table after the interrupt: stored points ok, the rest pending
    table = pq.read_table(out / "results.parquet").to_pylist()
    assert sum(r["status"] == "ok" for r in table) == len(stored_before)
    assert sum(r["status"] == "pending" for r in table) == 10 - len(stored_before)

    spec = load_spec(spec_file)
    res = run_sweep(spec, progress=False, log=None)
    assert res.skipped == len(stored_before) and res.computed == 10 - len(stored_before)
    assert res.counts == {"ok": 10}
    keys = [row["key"] for f in SweepStore(out).files() for row in json.loads(f.read_text())]
    assert sorted(keys) == sorted(p.key for p in spec.points())  # each exactly once
    table = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["index"] for r in table] == list(range(10))
    assert len(SweepStore(out).finished()) == 10


@pytest.mark.slow
@pytest.mark.subprocess
def test_cli_sweep_writes_tables_and_plots(tmp_path, built_default):
    spec_file = tmp_path / "one.toml"
    spec_file.write_text(_toml(FAST, {"gamma": [2.0, 3.0]}, workers=2))
    out = tmp_path / "res"
    p = subprocess.run([sys.executable, "-m", "vsa_embody", "sweep", str(spec_file), "--out",
                        str(out), "-q"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "2 points: 2 ok" in p.stdout and "2 computed" in p.stdout
    assert re.search(r"Dask dashboard at http://[^ ]+:\d+/status", p.stderr), p.stderr
    assert (out / "plots" / "gamma.png").stat().st_size > 1000
    assert Path(out / "results.csv").exists()


@pytest.mark.slow
@pytest.mark.subprocess
def test_a_killed_worker_loses_no_point(tmp_path, built_default):
    """SIGKILL one worker process of an existing cluster mid-sweep: Dask reruns its task
    elsewhere, and every point ends up stored once."""
    import threading

    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        spec = spec_from_dict({"base": {**FAST, "horizon": 3.0},
                               "axes": {"x1_0": {"linspace": [-2.0, -1.0, 6]}},
                               "out": str(tmp_path / "out")})
        killed = []

        def kill_one_worker() -> None:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not SweepStore(tmp_path / "out").files():
                time.sleep(0.02)
            with Client(cluster.scheduler_address) as c:
                pid = next(iter(c.run(os.getpid).values()))
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        t = threading.Thread(target=kill_one_worker)
        t.start()
        res = run_sweep(spec, scheduler=cluster.scheduler_address, progress=False, log=None)
        t.join()
    assert killed and res.failed == 0 and res.counts == {"ok": 6}
    keys = [row["key"] for f in SweepStore(tmp_path / "out").files()
            for row in json.loads(f.read_text())]
    assert sorted(keys) == sorted(p.key for p in spec.points())


def test_a_spec_that_is_not_a_regular_file_is_refused_not_read(tmp_path):
    """A FIFO nobody writes to would block a plain read forever: refused at once."""
    fifo = tmp_path / "spec.toml"
    os.mkfifo(fifo)
    with pytest.raises(ProblemError, match="is not a regular file"):
        load_spec(fifo)
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 2000 + "]" * 2000 + "\n")
    with pytest.raises(ProblemError, match="deep|malformed"):
        load_spec(deep)
