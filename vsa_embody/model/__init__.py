"""The mathematical model: the closed-loop equations (stdlib only) and the problem.

- :mod:`.equations`: eq. 10, the law of eq. 14, the cost integrand of eq. 13 (packed into the
  pythonfmu FMUs, so standard library only).
- :mod:`.problem`: :class:`Motion` (the desired x1'' = phi(x1, x2)) and :class:`Problem`.
"""
