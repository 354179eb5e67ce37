"""The measured jet of Klemetsen's nozzle, handed to the engine as an :class:`sph.Profile`.

Klemetsen (2010) measured the velocity profile of a 37 mm jet with a pitot tube; the founding
thesis (Furnes 2013, NTNU MSc thesis,
appendix B.4) fitted it in three pieces of the radius r, with mm = 1000 r [m]:

* wake, r < 4.12 mm: V = 19.3 + 0.0286 mm + 0.042 mm^2 + 0.0369 mm^3 - 0.0075 mm^4 [m/s], the
  needle's wake;
* core, 4.12 <= r < 18 mm: V = 20.55 m/s;
* edge layer, r >= 18 mm: V falls linearly to 0 at the jet radius R = 18.5 mm.

The engine knows nothing of this nozzle: the app samples the fit into a table.
"""

from __future__ import annotations

import numpy as np

from sph import Profile

JET_RADIUS = 0.0185
"""Radius R of the measured jet [m] (d_j = 37 mm)."""
WAKE_RADIUS = 0.00412
"""Outer radius of the needle's wake [m]."""
CORE_RADIUS = 0.018
"""Outer radius of the uniform core, where the edge layer starts [m]."""
EDGE_WIDTH = 0.0005
"""Width R - 18 mm of the edge layer [m]."""
CORE_SPEED = 20.55
"""Speed of the core [m/s]."""
WAKE_POLYNOMIAL = (19.3, 0.0286, 0.042, 0.0369, -0.0075)
"""Coefficients c_k of the wake's V = sum_k c_k mm^k [m/s], k = 0 ... 4."""


def klemetsen_speed(r):
    """Klemetsen's pitot profile V(r) [m/s] of the 37 mm jet, r [m] (Furnes 2013, appendix B.4).

    >>> [round(float(v), 3) for v in klemetsen_speed([0.0, 0.00412, 0.01, 0.018, 0.0185])]
    [19.3, 20.55, 20.55, 20.55, 0.0]
    """
    r = np.abs(np.asarray(r, float))
    mm = 1000.0 * r
    c = WAKE_POLYNOMIAL
    wake = c[0] + c[1] * mm + c[2] * mm**2 + c[3] * mm**3 + c[4] * mm**4
    edge = CORE_SPEED / EDGE_WIDTH * (JET_RADIUS - r)
    return np.where(r < WAKE_RADIUS, wake, np.where(r < CORE_RADIUS, CORE_SPEED, np.clip(edge, 0.0, None)))


def klemetsen_profile(radius: float = JET_RADIUS, samples: int = 400) -> Profile:
    """The measured profile as a piecewise-linear table: ``samples`` radii over [0, R] and the
    two breaks of the fit, rescaled to a jet of radius ``radius`` [m] (the shape, not the speed).

    >>> p = klemetsen_profile()
    >>> round(float(p(0.01)), 3), round(float(p(JET_RADIUS)), 6)
    (20.55, 0.0)
    """
    r = np.linspace(0.0, JET_RADIUS, samples)
    r = np.union1d(r, [WAKE_RADIUS, CORE_RADIUS])
    return Profile(tuple(r * radius / JET_RADIUS), tuple(klemetsen_speed(r)))
