"""Designs by name, and the summaries a CLI ``vsa-embody design NAME`` prints.

:func:`get_design` builds a design from its registry name and parameters
(strings such as ``"0.5"`` are accepted, as a CLI hands them over);
:func:`describe_design` evaluates the change of coordinates S at an operating
point (r̄, k) and reports dS/dq, M~ (eq. 9), the control metric W to use and
how far Assumption 1 fails; :func:`format_design` renders that as text;
:func:`metric_from_design` gives just W = (w11, w12, w22) for
``Problem(metric=...)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .. import defaults as D
from ..errors import InfeasibleError, ProblemError
from ..model.problem import check_finite
from .antagonistic import DEFAULT_POINT, AntagonisticCubic, AntagonisticQuadratic
from .base import Design
from .coordinates import (
    assumption1_measure,
    coordinates_for,
    metric_entries,
    pseudo_mass_matrix,
)
from .qbmove import QbMove

#: Registry: name -> design class.
DESIGNS: dict[str, type[Design]] = {
    AntagonisticQuadratic.name: AntagonisticQuadratic,
    AntagonisticCubic.name: AntagonisticCubic,
    QbMove.name: QbMove,
}

#: Parameters each design accepts by name (``--param name=value``).
_PHYSICAL = ("spring_constant", "motor_inertia", "inertia_1", "inertia_2")
_METRIC = {"antagonistic-quadratic": ("w11", "w12", "w22"),
           "antagonistic-cubic": ("w11", "w12", "w22", "stiffness"),
           "qbmove": ()}
#: Physical parameters a design takes beyond ``_PHYSICAL``.
_PHYSICAL_EXTRA = {"qbmove": ("spring_rate",)}

#: Default half-widths of the operating box of :func:`describe_design`:
#: r̄ ± 2.5 m and k ± 20 %, which covers the paper's Duffing runs
#: (r̄ in [-2.34, 2.31], k in [3.16, 4.44] around DEFAULT_POINT).
DEFAULT_BOX_HALFWIDTH = (2.5, 0.2)


def design_parameters(name: str) -> tuple[str, ...]:
    """Parameter names accepted by design ``name``."""
    _check_name(name)
    return _PHYSICAL + _PHYSICAL_EXTRA.get(name, ()) + _METRIC[name]


def _check_name(name: str) -> None:
    if name not in DESIGNS:
        raise ProblemError(f"unknown design {name!r}; choose one of {', '.join(DESIGNS)}")


def get_design(name: str | Design, **params) -> Design:
    """The design ``name`` with parameters ``params``.

    Either physical parameters (``spring_constant``; ``motor_inertia`` for both
    motors or ``inertia_1``, ``inertia_2``) or the metric it should realise
    (``w11``, ``w22``, optional ``w12``, and for the cubic design the
    ``stiffness`` at which M~ = W), through the design's ``from_metric``.
    Defaults give W = diag(1, 4) (Table 1).  A :class:`Design` is passed
    through (no parameters allowed).  Unknown names or parameters, bad values
    and mixing the two ways raise :class:`ProblemError` naming them.
    """
    if isinstance(name, Design):
        if params:
            raise ProblemError(f"parameters {sorted(params)} given with a built design {name!r}")
        return name
    _check_name(name)
    allowed = design_parameters(name)
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ProblemError(f"unknown parameter(s) {', '.join(map(repr, unknown))} for design "
                           f"{name!r}; it takes {', '.join(allowed)}")
    values = {k: check_finite(k, v) for k, v in params.items()}
    cls = DESIGNS[name]
    metric_keys = [k for k in values if k in _METRIC[name]]
    physical_keys = [k for k in values if k in _PHYSICAL + _PHYSICAL_EXTRA.get(name, ())]
    if metric_keys and physical_keys:
        raise ProblemError(f"give design {name!r} either physical parameters "
                           f"({', '.join(physical_keys)}) or a metric "
                           f"({', '.join(metric_keys)}), not both")
    if metric_keys:
        return cls.from_metric(**values)
    if "motor_inertia" in values and ("inertia_1" in values or "inertia_2" in values):
        raise ProblemError("give motor_inertia (both motors) or inertia_1/inertia_2, not both")
    m = values.pop("motor_inertia", getattr(cls, "default_inertia", D.MOTOR_INERTIA))
    inertia = (values.pop("inertia_1", m), values.pop("inertia_2", m))
    return cls(inertia=inertia, **values)


def metric_from_design(design: str | Design = "antagonistic-quadratic", *,
                       equilibrium: float | None = None, stiffness: float | None = None,
                       coordinates="auto", **params) -> tuple[float, float, float]:
    """W = M~ (eq. 9) of a design at (r̄, k) as (w11, w12, w22) for ``Problem(metric=...)``.

    The operating point defaults to :data:`DEFAULT_POINT`; for an exact design
    the point does not matter.
    """
    d = get_design(design, **params)
    point = _point(equilibrium, stiffness, d)
    coords = coordinates_for(d, coordinates)
    return metric_entries(pseudo_mass_matrix(d, coords.inverse(*point), coords))


def default_point(design: Design) -> tuple[float, float]:
    """The design's operating point (r̄, k) of the reports: its ``default_point``, else
    :data:`DEFAULT_POINT` (the paper's Duffing case near its optimum)."""
    return getattr(design, "default_point", DEFAULT_POINT)


def _point(equilibrium, stiffness, design: Design) -> tuple[float, float]:
    rb0, k0 = default_point(design)
    rb = rb0 if equilibrium is None else check_finite("equilibrium", equilibrium)
    k = k0 if stiffness is None else check_finite("stiffness", stiffness, positive=True)
    return rb, k


def force_nonlinearity(design: Design, q, span: float, points: int = 41,
                       coordinates=None) -> float:
    """Max |F(q, r) - k (r̄ - r)| / max |k (r̄ - r)| over r in r̄ ± span at fixed q.

    0 (to rounding) when the output behaves as the linear spring of eq. 10.
    """
    coords = coordinates_for(design, "auto" if coordinates is None else coordinates)
    rb, k = coords.S(q)
    rs = np.linspace(rb - span, rb + span, int(points))
    lin = k * (rb - rs)
    F = np.array([design.output_force(q, float(r)) for r in rs])
    return float(np.max(np.abs(F - lin)) / np.max(np.abs(lin)))


def describe_design(name: str | Design = "antagonistic-quadratic", *,
                    equilibrium: float | None = None, stiffness: float | None = None,
                    box=None, points: int = 5, coordinates="auto", **params) -> dict:
    """Everything about a design's change of coordinates at one operating point.

    Returns a JSON-ready dict: ``design`` (name), ``parameters``,
    ``coordinates`` ('analytic' or 'numeric'), ``point`` (r̄, k),
    ``configuration`` q = S^-1(r̄, k), ``S`` (S(q), the round trip),
    ``dS_dq``, ``pseudo_mass_matrix`` M~, ``metric`` (w11, w12, w22) to pass
    as ``Problem(metric=...)``, ``assumption1`` (see
    :func:`vsa_embody.designs.coordinates.assumption1_measure`, over ``box``,
    default r̄ ± 2.5, k ± 20 %) and ``force_nonlinearity`` over r̄ ± 2.5.
    """
    d = get_design(name, **params)
    point = _point(equilibrium, stiffness, d)
    coords = coordinates_for(d, coordinates)
    q = coords.inverse(*point)
    J = np.array(coords.jacobian(q))
    Mt = pseudo_mass_matrix(d, q, coords)
    hr, hk = getattr(d, "box_halfwidth", DEFAULT_BOX_HALFWIDTH)
    if box is None:
        box = ((point[0] - hr, point[0] + hr), (point[1] * (1 - hk), point[1] * (1 + hk)))
    a1 = assumption1_measure(d, box, points=points, coordinates=coords)
    return {
        "design": d.name, "parameters": d.parameters(),
        "coordinates": "analytic" if coords.exact else "numeric",
        "point": {"equilibrium": point[0], "stiffness": point[1]},
        "configuration": list(q), "S": list(coords.S(q)), "dS_dq": J.tolist(),
        "pseudo_mass_matrix": Mt.tolist(), "metric": list(metric_entries(Mt)),
        "assumption1": a1.to_dict(),
        "force_nonlinearity": force_nonlinearity(d, q, hr, coordinates=coords),
        "force_span": hr,
    }


def check_finite_tree(obj, path: str = "") -> None:
    """InfeasibleError naming the first non-finite number in a nested result such as
    :func:`describe_design`'s (``path`` like ``dS_dq[1][0]``)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            check_finite_tree(v, f"{path}.{k}" if path else str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            check_finite_tree(v, f"{path}[{i}]")
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise InfeasibleError(f"{path} = {obj}: not finite for these parameters")


def format_design(info: Mapping) -> str:
    """Text report of :func:`describe_design`."""
    p = info["point"]
    a1 = info["assumption1"]
    J, Mt, (w11, w12, w22) = info["dS_dq"], info["pseudo_mass_matrix"], info["metric"]
    params = ", ".join(f"{k} = {v:.6g}" for k, v in info["parameters"].items())
    (rlo, rhi), (klo, khi) = a1["box"]
    lines = [
        f"design {info['design']}: {params}",
        f"change of coordinates S: {info['coordinates']}",
        f"operating point  r̄ = {p['equilibrium']:.6g}, k = {p['stiffness']:.6g}",
        f"configuration    q = S^-1(r̄, k) = ({info['configuration'][0]:.6g}, "
        f"{info['configuration'][1]:.6g})   S(q) = ({info['S'][0]:.6g}, {info['S'][1]:.6g})",
        f"dS/dq            [[{J[0][0]:.6g}, {J[0][1]:.6g}], [{J[1][0]:.6g}, {J[1][1]:.6g}]]",
        f"M~ (eq. 9)       [[{Mt[0][0]:.6g}, {Mt[0][1]:.6g}], [{Mt[1][0]:.6g}, {Mt[1][1]:.6g}]]",
        f"metric W         w11 = {w11:.6g}, w12 = {w12:.3g}, w22 = {w22:.6g}",
        f"Assumption 1     max rel. variation of dS/dq = {a1['measure']:.3g}, of M~ = "
        f"{a1['metric_variation']:.3g} over r̄ in [{rlo:.4g}, {rhi:.4g}], "
        f"k in [{klo:.4g}, {khi:.4g}] ({a1['points']}x{a1['points']} grid)",
        f"force linearity  max |F - k (r̄ - r)| / max |k (r̄ - r)| = "
        f"{info['force_nonlinearity']:.3g} over r̄ ± {info['force_span']:g}",
    ]
    return "\n".join(lines)
