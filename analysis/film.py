r"""Water-film thickness on a wall: the distance along the wall normal to the free surface.

The free surface is where the kernel sum of the particles, fluid and wall together,

.. math:: S(x) = \sum_j V_j W(x - x_j), \qquad V_j = m_j / \rho_j,

falls through 1/2: inside the water and at the wall (whose particles fill the other half of the
support) S is 1, in the air 0, and on a flat free surface of a lattice 1/2 at the surface itself,
half a spacing beyond the outermost particles (the free-surface detection of Marrone et al. 2010
uses the same sum, there as the smallest eigenvalue of the renormalisation matrix; the plain sum
is enough to locate a surface, not to classify particles). Marching from the wall surface along
its normal, the thickness is the first distance where S < 1/2, found between two march points by
linear interpolation. This is what DualSPHysics's MeasureTool "height" gives from a mass
threshold (the thesis's fig. 6.4.12), with the threshold stated.

References
----------
A. Marrone, A. Colagrossi, D. Le Touzé, G. Graziani (2010). Fast free-surface detection and
level-set function definition in SPH solvers. J. Comput. Phys. 229, 3652-3663.
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, §6.4.2.2.
"""

from __future__ import annotations

import numpy as np

from analysis.probes import interpolate

SURFACE_SUM = 0.5
"""Kernel sum S that marks the free surface [-]."""


def film_thickness(fields, stations, normals, h, *, kinds, max_thickness, step=None):
    """Film thickness at wall stations, along their normals.

    Parameters
    ----------
    fields : sph.results.Fields or alike
        Particle fields at one instant (``dim``, ``position``, ``density``, ``mass``, ``kind``).
    stations : array_like, shape (n, dim) or (n, 3)
        Points on the wall surface [m].
    normals : array_like, shape like ``stations``
        Unit wall normals into the fluid [-].
    h : float
        Smoothing length [m].
    kinds : sequence of int
        Particle kinds of the kernel sum: the fluid (-1) and the wall's body index.
    max_thickness : float
        Farthest distance from the wall searched [m].
    step : float, optional
        March step [m] (h / 8 by default).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Thickness [m]: 0 where the wall is dry (S < 1/2 at the wall), ``max_thickness`` where
        the surface lies beyond it.

    Examples
    --------
    A flat layer 10 spacings deep on 4 wall layers is 10 spacings thick:

    >>> from types import SimpleNamespace
    >>> dp = 0.01
    >>> g = (np.arange(30) + 0.5) * dp
    >>> x, y = np.meshgrid(g, (np.arange(-4, 10) + 0.5) * dp, indexing="ij")
    >>> pos = np.stack([x.ravel(), y.ravel(), 0 * x.ravel()], axis=1)
    >>> f = SimpleNamespace(dim=2, position=pos, density=np.full(len(pos), 1e3), mass=np.full(len(pos), 0.1),
    ...                     kind=np.where(pos[:, 1] < 0, 0, -1))
    >>> t = film_thickness(f, [[0.15, 0.0]], [[0.0, 1.0]], 1.7 * dp, kinds=(-1, 0), max_thickness=0.2)
    >>> round(float(t[0] / dp), 1)
    10.0
    """
    stations = np.atleast_2d(np.asarray(stations, dtype=float))
    normals = np.atleast_2d(np.asarray(normals, dtype=float))
    dim = int(fields.dim)
    stations, normals = stations[:, :dim], normals[:, :dim]
    step = h / 8.0 if step is None else step
    distance = np.arange(0.0, max_thickness + 0.5 * step, step)
    points = stations[:, None, :] + distance[None, :, None] * normals[:, None, :]
    reading = interpolate(fields, points.reshape(-1, dim), h, "density", kinds=kinds, order=0, min_shepard=np.inf)
    total = reading.shepard.reshape(len(stations), len(distance))
    thickness = np.full(len(stations), max_thickness)
    below = total < SURFACE_SUM
    for k in range(len(stations)):
        first = np.flatnonzero(below[k])
        if len(first) == 0:
            continue
        i = first[0]
        if i == 0:
            thickness[k] = 0.0
            continue
        s0, s1 = total[k, i - 1], total[k, i]
        thickness[k] = distance[i - 1] + (s0 - SURFACE_SUM) / (s0 - s1) * step
    return thickness


__all__ = ["SURFACE_SUM", "film_thickness"]
