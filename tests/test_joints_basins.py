"""JointsOptimum.basins: the distinct local minima the Nelder-Mead starts ended in."""

from __future__ import annotations

from vsa_embody.search.joints import JointsOptimum


def _optimum(ends) -> JointsOptimum:
    starts = [{"start": [0.0, 0.0], "x3_0": x, "J": J, "nfev": 1} for x, J in ends]
    best = min(ends, key=lambda e: e[1])
    return JointsOptimum(x3_0=best[0], x4_0=[1.0, 1.0], J=best[1], box=[[-1, 1], [-1, 1]],
                         grid_points=5, grid_best={"J": 1.0, "x3_0": [0, 0]}, starts=starts,
                         agree=1, spread=0.0, tolerance=1e-4, evaluations=10, engine="x")


def test_ends_within_tolerance_are_one_basin_and_basins_are_sorted():
    o = _optimum([([0.5, 0.1], 3.0), ([0.1, 0.2], 1.0), ([0.10005, 0.2], 1.0 + 1e-6),
                  ([0.7, 0.7], 1.0 + 1e-12)])
    basins = o.basins()
    assert [b["starts"] for b in basins] == [3, 1]  # the last: same J to 1e-9, another x3°
    assert basins[0]["J"] == 1.0 and basins[0]["x3_0"] == [0.1, 0.2]
    assert basins[1]["J"] == 3.0
