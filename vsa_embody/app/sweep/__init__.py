"""Design sweeps: ``vsa-embody sweep SPEC.toml``.

A spec (:mod:`.spec`) gives base scenario settings and axes; every grid point gets
the optimal embodiment with variable and fixed stiffness and, optionally, the
physical plant's motor work (:mod:`.evaluate`).  Points run as Dask tasks
(:mod:`.execute`), finished ones are stored as they complete and skipped by a
rerun (:mod:`.store`), and the merged table is plotted per pair of axes
(:mod:`.plots`).  See ``docs/sweeps.md``.
"""

from .execute import SweepSummary, run_sweep
from .spec import SweepSpec, load_spec, spec_from_dict
from .store import SweepStore

__all__ = ["SweepSpec", "SweepStore", "SweepSummary", "load_spec", "run_sweep",
           "spec_from_dict"]
