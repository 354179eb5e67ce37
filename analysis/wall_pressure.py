"""Wall pressure along a curve on a body: the pressure of its boundary particles next to the curve.

With the walls of Adami et al. (2012) a boundary particle carries the pressure extrapolated from
the fluid to its own position (:mod:`sph.walls`), so the surface layer of a body, half a spacing
beneath the wetted surface, reads the wall pressure as a pressure tap does. The particles within
a distance of a curve drawn on the surface (a centreline) are projected onto it and carry its
parameter (e.g. the position angle θ); :func:`mean_at` averages them about given parameter
values, the taps of an experiment.

References
----------
S. Adami, X. Y. Hu, N. A. Adams (2012). A generalized wall boundary condition for smoothed
particle hydrodynamics. J. Comput. Phys. 231, 7057-7075.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree


class CurveSample(NamedTuple):
    """Particles next to a curve: their index, curve parameter and distance from the curve.

    Attributes
    ----------
    index : numpy.ndarray of int
        Indices of the particles into the arrays passed in.
    parameter : numpy.ndarray
        Curve parameter of the closest curve point (units of the parameter).
    distance : numpy.ndarray
        Distance from the curve [m].
    """

    index: np.ndarray
    parameter: np.ndarray
    distance: np.ndarray


def particles_along_curve(positions, curve, parameter, max_distance, resolution=None):
    """The particles within ``max_distance`` of a polyline, with the parameter of their closest point.

    Parameters
    ----------
    positions : array_like, shape (n, d)
        Particle positions [m].
    curve : array_like, shape (m, d)
        The curve's points in order [m].
    parameter : array_like, shape (m,)
        Parameter at the curve points (e.g. θ [deg] or arc length [m]), interpolated linearly.
    max_distance : float
        Largest distance from the curve [m].
    resolution : float, optional
        Spacing the curve is refined to before the closest point is looked up [m]
        (``max_distance / 10`` by default).

    Returns
    -------
    CurveSample

    Examples
    --------
    >>> s = particles_along_curve([[0.5, 0.01], [0.2, 0.5]], [[0.0, 0.0], [1.0, 0.0]], [0.0, 10.0], 0.02)
    >>> s.index.tolist(), round(float(s.parameter[0]), 3)
    ([0], 5.0)
    """
    x = np.atleast_2d(np.asarray(positions, dtype=float))
    c = np.asarray(curve, dtype=float)[:, : x.shape[1]]
    t = np.asarray(parameter, dtype=float)
    resolution = max_distance / 10.0 if resolution is None else resolution
    length = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(c, axis=0), axis=1))]
    s = np.linspace(0.0, length[-1], max(int(np.ceil(length[-1] / resolution)) + 1, 2))
    fine = np.stack([np.interp(s, length, c[:, k]) for k in range(c.shape[1])], axis=1)
    distance, nearest = cKDTree(fine).query(x)
    near = distance <= max_distance
    return CurveSample(np.flatnonzero(near), np.interp(s[nearest[near]], length, t), distance[near])


def mean_at(parameter, values, targets, half_width):
    """Mean of ``values`` whose parameter lies within ``half_width`` of each target (NaN if none).

    Examples
    --------
    >>> mean_at([1.0, 2.0, 3.0, 10.0], [1.0, 2.0, 3.0, 4.0], [2.0, 6.0], 1.0).tolist()
    [2.0, nan]
    """
    p, v = np.asarray(parameter, dtype=float), np.asarray(values, dtype=float)
    out = np.full(len(np.atleast_1d(targets)), np.nan)
    for k, target in enumerate(np.atleast_1d(np.asarray(targets, dtype=float))):
        inside = np.abs(p - target) <= half_width
        if inside.any():
            out[k] = v[inside].mean()
    return out


__all__ = ["CurveSample", "mean_at", "particles_along_curve"]
