"""Output files of the application: JSON, CSV and figures, written atomically.

The atomic writing and the checks of an output path (before a long run) are
:mod:`vsa_embody.atomic`'s, re-exported here beside the formats; :func:`check_distinct`
refuses two outputs naming one file.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported where used: the CLI starts without numpy (SIGINT, speed)
    import numpy as np

from ..atomic import (
    atomic_path,
    check_output,
    check_output_dir,
    resolve_output,
    write_bytes,
    write_text,
)
from ..errors import ProblemError

__all__ = ["atomic_path", "check_distinct", "check_figure_format", "check_output",
           "check_output_dir", "resolve_output", "save_figure", "to_json", "write_bytes",
           "write_csv", "write_json", "write_text"]


def check_distinct(outputs: Mapping[str, str | os.PathLike | None]) -> None:
    """Two outputs naming the same file is a usage error (``--csv x --plot x``)."""
    seen: dict[str, str] = {}
    for flag, path in outputs.items():
        if path is None:
            continue
        key = os.path.realpath(os.fspath(path))
        if key in seen:
            raise ProblemError(f"{seen[key]} and {flag} name the same file {os.fspath(path)!r}")
        seen[key] = flag


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    np = sys.modules.get("numpy")  # not imported: no value can be a numpy one
    if np is not None and isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def to_json(obj, indent: int | None = 2) -> str:
    """JSON text of ``obj``; numpy values become plain numbers, inf/NaN become null."""
    return json.dumps(_jsonable(obj), indent=indent)


def write_json(path: str | os.PathLike, obj) -> Path:
    """Write ``obj`` as JSON to ``path`` atomically."""
    return write_text(path, to_json(obj) + "\n")


def write_csv(path: str | os.PathLike, columns: Mapping[str, np.ndarray]) -> Path:
    """Write named columns (``time`` first, as fmpy does) to CSV atomically."""
    import numpy as np
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    for row in data:
        writer.writerow([repr(float(v)) for v in row])
    return write_text(path, buf.getvalue())


def save_figure(fig, path: str | os.PathLike, dpi: int = 150) -> Path:
    """Save a matplotlib figure, see :func:`write_bytes`."""
    check_figure_format(path)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format=Path(path).suffix.lstrip(".").lower() or "png")
    return write_bytes(path, buf.getvalue())


def check_figure_format(path: str | os.PathLike | None) -> None:
    """A figure path's suffix must name a format matplotlib writes (none: PNG)."""
    if path is None:
        return
    fmt = Path(path).suffix.lstrip(".").lower()
    if not fmt:
        return
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    known = FigureCanvasAgg.get_supported_filetypes()
    if fmt not in known:
        raise ProblemError(f"figure {os.fspath(path)!r}: unknown format {fmt!r}; use one of "
                           f"{', '.join(sorted(known))}")
