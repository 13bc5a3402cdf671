"""``vsa-embody sweep SPEC --plot-only``: the plots redrawn from the store while another
sweep holds the folder's lock, from complete records only; bad uses are one-line errors."""

from __future__ import annotations

import fcntl
import os

from vsa_embody.app.cli import main
from vsa_embody.app.sweep import SweepStore, load_spec
from vsa_embody.app.sweep.evaluate import empty_row
from vsa_embody.app.sweep.store import LOCK_NAME

SPEC = """out = "{out}"
[base]
horizon = 1.0
rtol = 1e-6
atol = 1e-9
grid_points = 5
xatol = 1e-4
[axes]
gamma = [2.0, 3.0]
x1_0 = [-2.0, -1.5]
"""


def _finished(point, J: float) -> dict:
    """A stored row of ``point`` as a worker returns it (the figures made up: this tests
    the drawing, not the optimum)."""
    row = empty_row({"index": point.index, "key": point.key, "values": point.values})
    row.update(status="ok", J=J, J_fixed=1.1 * J, saving=1 - 1 / 1.1, seconds=0.1)
    return row


def test_plot_only_draws_the_stored_points_while_a_sweep_holds_the_lock(tmp_path, capsys):
    out = tmp_path / "out"
    spec_file = tmp_path / "spec.toml"
    spec_file.write_text(SPEC.format(out=out))
    spec = load_spec(spec_file)
    store = SweepStore(out)
    store.save([_finished(p, J) for p, J in zip(spec.points()[:2], (3.0, 4.0))])
    (store.points_dir / ".next.json.tmp1").write_text('[{"key": "x", "status": "o')  # mid-write
    with open(out / LOCK_NAME, "w") as held:  # another open file: flock conflicts with it
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert main(["sweep", str(spec_file), "--plot-only"]) == 0
    assert "2 of 4 points finished (2 ok)" in capsys.readouterr().out
    assert (out / "plots" / "gamma__x1_0.png").stat().st_size > 1000
    assert not (out / "results.parquet").exists()  # it computes and merges nothing


def test_plot_only_without_a_store_or_with_no_plots_is_one_line(tmp_path, capsys):
    spec_file = tmp_path / "spec.toml"
    spec_file.write_text(SPEC.format(out=tmp_path / "none"))
    assert main(["sweep", str(spec_file), "--plot-only"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no sweep store in" in err
    assert main(["sweep", str(spec_file), "--plot-only", "--no-plots"]) == 2
    assert "give one" in capsys.readouterr().err
    assert not os.path.exists(tmp_path / "none")


def test_a_point_file_being_written_is_not_read(tmp_path):
    """A live sweep writes each point file as a hidden temporary and renames it; a reader
    beside it (``--plot-only``, a resume) reads the renamed files only, not half a file."""
    from vsa_embody.app.sweep import SweepStore

    store = SweepStore(tmp_path)
    store.points_dir.mkdir(parents=True)
    (store.points_dir / "abc.json").write_text('[{"key": "k1", "status": "ok"}]')
    (store.points_dir / ".def.json.x1y2z3w4.json").write_text('[{"key": "k2", "sta')
    assert [f.name for f in store.files()] == ["abc.json"]
    assert list(store.finished()) == ["k1"]
