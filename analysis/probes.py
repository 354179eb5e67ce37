r"""Probes: SPH-interpolated fields at points, read from saved particle fields.

A probe at a point :math:`x` sums over the particles :math:`j` within the kernel support,
with the particle volumes :math:`V_j = m_j / \rho_j` and the Wendland (1995) C2 kernel
:math:`W` of support 2h (the engine's kernel, :mod:`sph.kernels`):

* the **Shepard sum** :math:`S(x) = \sum_j V_j W(x - x_j)`, the completeness of the kernel
  support (1 inside the fluid, about 0.5 on a free surface or a wall, 0 in air). A probe whose
  sum is below ``min_shepard`` reads NaN: *empty*, not zero, so a probe in air or in a spray
  never passes for a pressure of 0 Pa;
* the value of the field, by default with the first-order (linear) moving-least-squares
  correction: :math:`f(x) \approx a + b \cdot (x_j - x)` fitted with the weights
  :math:`V_j W(x - x_j)`, whose :math:`a` is exact for a linear field, whatever the particle
  arrangement, also where the support is truncated by a wall or a free surface (Liu & Liu 2006;
  the 'corrected kernel' of Bonet & Lok 1999 in interpolation form). ``order=0`` gives the
  Shepard-normalised mean :math:`\sum_j f_j V_j W / S`, exact for constants only.

Only NumPy and SciPy (:class:`scipy.spatial.cKDTree`); the fields are any object with the
attributes of :class:`sph.results.Fields` (``dim``, ``position``, ``density``, ``mass``,
``kind`` and the sampled quantity).

References
----------
H. Wendland (1995). Piecewise polynomial, positive definite and compactly supported radial
functions of minimal degree. Adv. Comput. Math. 4, 389-396.
D. Shepard (1968). A two-dimensional interpolation function for irregularly-spaced data.
Proc. 23rd ACM National Conference, 517-524.
J. Bonet, T.-S. L. Lok (1999). Variational and momentum preservation aspects of smooth particle
hydrodynamic formulations. Comput. Methods Appl. Mech. Eng. 180, 97-115.
M. B. Liu, G. R. Liu (2006). Restoring particle consistency in smoothed particle hydrodynamics.
Appl. Numer. Math. 56, 19-36.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

FLUID_KIND = -1
"""``kind`` of fluid particles in the engine's fields."""
WENDLAND_ALPHA = {2: 7.0 / (4.0 * math.pi), 3: 21.0 / (16.0 * math.pi)}
"""Normalisation of the Wendland C2 kernel of support 2h, W = alpha / h^dim w(r / h) [-]."""
MIN_SHEPARD = 0.5
"""Default completeness below which a probe reads empty (NaN) [-]."""
MAX_CONDITION = 1.0e10
"""Largest condition number of a probe's moment matrix for its linear fit; above it (neighbours
all on a line, say) the probe falls back to the Shepard mean [-]."""


def wendland(r, h, dim):
    r"""The Wendland C2 kernel of support 2h.

    .. math:: W(r) = \frac{\alpha_D}{h^D} \left(1 - \frac{q}{2}\right)^4 (2q + 1), \quad q = r/h < 2.

    Parameters
    ----------
    r : array_like
        Distances [m].
    h : float
        Smoothing length [m].
    dim : {2, 3}
        Space dimension.

    Returns
    -------
    numpy.ndarray
        W(r) [1/m^dim].

    Examples
    --------
    The kernel integrates to one over its support (2D, h = 1):

    >>> r = np.linspace(0.0, 2.0, 20001)
    >>> round(float(np.trapezoid(2.0 * np.pi * r * wendland(r, 1.0, 2), r)), 6)
    1.0
    """
    q = np.asarray(r, dtype=float) / h
    w = np.where(q < 2.0, (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0), 0.0)
    return WENDLAND_ALPHA[dim] / h**dim * w


class ProbeReading(NamedTuple):
    """What a set of probes read.

    Attributes
    ----------
    value : numpy.ndarray
        Interpolated field at each point, shape (n,) or (n, k) for a vector field (its unit);
        NaN where the probe is empty.
    shepard : numpy.ndarray
        Shepard sum S at each point, shape (n,) [-].
    neighbours : numpy.ndarray
        Particles within the support of each point, shape (n,) [-].
    """

    value: np.ndarray
    shepard: np.ndarray
    neighbours: np.ndarray

    @property
    def empty(self):
        """Mask of the probes that read nothing (Shepard sum below the threshold)."""
        return np.isnan(self.value if self.value.ndim == 1 else self.value[:, 0])


def interpolate(fields, points, h, quantity="pressure", *, kinds=(FLUID_KIND,), order=1, min_shepard=MIN_SHEPARD):
    """Kernel-interpolated field of saved particles at points.

    Parameters
    ----------
    fields : sph.results.Fields or alike
        Particle fields at one instant: ``dim``, ``position`` (N, 3) [m], ``density``
        [kg/m^3], ``mass`` [kg], ``kind`` and the array named ``quantity``.
    points : array_like, shape (n, dim) or (n, 3)
        Probe points [m] (2D points may omit z).
    h : float
        Smoothing length [m] (the run's h_over_dp * dp).
    quantity : str, optional
        Attribute of ``fields`` to sample, e.g. ``"pressure"`` [Pa] or ``"velocity"`` [m/s].
    kinds : sequence of int, optional
        Particle kinds that take part (default: the fluid only; wall particles of Adami walls
        carry an extrapolated pressure and may be added by their body index).
    order : {0, 1}, optional
        0: Shepard-normalised sum (exact for constants); 1: linear moving least squares (exact
        for linear fields), falling back to order 0 where the moment matrix is singular (fewer
        neighbours than unknowns, or all on a line).
    min_shepard : float, optional
        Completeness below which a probe reads NaN [-].

    Returns
    -------
    ProbeReading

    Raises
    ------
    ValueError
        For an unknown order, a non-positive h, or points of the wrong shape.

    Examples
    --------
    A linear pressure on a 2D lattice is read exactly inside it, and not at all in the air:

    >>> from types import SimpleNamespace
    >>> g = (np.arange(20) + 0.5) * 0.1
    >>> x, y = np.meshgrid(g, g, indexing="ij")
    >>> pos = np.stack([x.ravel(), y.ravel(), 0 * x.ravel()], axis=1)
    >>> f = SimpleNamespace(dim=2, position=pos, density=np.full(400, 1000.0), mass=np.full(400, 10.0),
    ...                     kind=np.full(400, -1), pressure=3.0 * pos[:, 0] - 2.0 * pos[:, 1])
    >>> r = interpolate(f, [[1.03, 0.77], [5.0, 5.0]], h=0.17)
    >>> round(float(r.value[0]), 9), bool(r.empty[1])
    (1.55, True)
    """
    if order not in (0, 1):
        raise ValueError(f"order must be 0 or 1 (got {order})")
    if not (math.isfinite(h) and h > 0.0):
        raise ValueError(f"smoothing length h must be > 0 (got {h})")
    dim = int(fields.dim)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.shape[1] not in (dim, 3):
        raise ValueError(f"probe points need {dim} or 3 columns (got {pts.shape[1]})")
    pts = pts[:, :dim]
    take = np.isin(fields.kind, np.asarray(kinds))
    x = np.asarray(fields.position, dtype=float)[take, :dim]
    volume = np.asarray(fields.mass, dtype=float)[take] / np.asarray(fields.density, dtype=float)[take]
    data = np.asarray(getattr(fields, quantity), dtype=float)[take]
    vector = data.ndim == 2
    data2 = data if vector else data[:, None]
    m = len(pts)
    owner, j = neighbour_pairs(x, pts, 2.0 * h)
    dx = x[j] - pts[owner]
    weight = volume[j] * wendland(np.linalg.norm(dx, axis=1), h, dim)
    shepard = np.bincount(owner, weight, m)
    count = np.bincount(owner, minlength=m)
    value = np.full((m, data2.shape[1]), np.nan)
    read = shepard >= min_shepard
    mean = np.stack([np.bincount(owner, weight * data2[j, c], m) for c in range(data2.shape[1])], axis=1)
    value[read] = mean[read] / shepard[read, None]
    if order == 1:
        fit, fitted = linear_fit(owner, dx, weight, data2[j], m, MAX_CONDITION)
        value[read & fitted] = fit[read & fitted]
    return ProbeReading(value if vector else value[:, 0], shepard, count)


def neighbour_pairs(positions, points, radius):
    """The (point, particle) pairs closer than ``radius``, as two index arrays.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, d)
        Particle positions [m].
    points : numpy.ndarray, shape (m, d)
        Query points [m].
    radius : float
        Search radius [m] (the kernel support 2h).

    Returns
    -------
    owner, other : numpy.ndarray of int
        Pair k joins point ``owner[k]`` and particle ``other[k]``; pairs grouped by point.

    >>> o, j = neighbour_pairs(np.array([[0.0], [1.0], [3.0]]), np.array([[0.5], [9.0], [2.9]]), 0.6)
    >>> o.tolist(), j.tolist()
    ([0, 0, 2], [0, 1, 2])
    """
    if len(positions) == 0 or len(points) == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    lists = cKDTree(positions).query_ball_point(points, radius)
    counts = np.fromiter((len(found) for found in lists), dtype=int, count=len(points))
    owner = np.repeat(np.arange(len(points)), counts)
    other = np.fromiter(itertools.chain.from_iterable(lists), dtype=int, count=int(counts.sum()))
    return owner, other


def linear_fit(owner, dx, weight, f, m, max_condition):
    r"""Weighted least-squares linear fits :math:`f \approx a + b \cdot dx`, one per owner: the
    first-order moving least squares (Liu & Liu 2006), all owners at once.

    Parameters
    ----------
    owner : numpy.ndarray of int, shape (k,)
        Owner (probe point or particle) of each pair, in [0, m).
    dx : numpy.ndarray, shape (k, d)
        Neighbour position relative to its owner's point [m].
    weight : numpy.ndarray, shape (k,)
        Weight of each pair (kernel value, times the volume for an interpolation).
    f : numpy.ndarray, shape (k, q)
        Neighbour values to fit.
    m : int
        Number of owners.
    max_condition : float
        Largest condition number of an owner's moment matrix for its fit to count: neighbours
        fewer than the unknowns, or all on a line (or plane in 3D), have no linear fit.

    Returns
    -------
    value : numpy.ndarray, shape (m, q)
        The fits' a, the value at dx = 0 (NaN where there is no fit).
    fitted : numpy.ndarray of bool, shape (m,)
        Owners with a fit.

    >>> dx = np.array([[-1.0], [0.0], [2.0], [-1.0]])
    >>> a, ok = linear_fit(np.array([0, 0, 0, 1]), dx, np.ones(4), 3.0 + 2.0 * dx, 2, 1e10)
    >>> a[0].round(12).tolist(), ok.tolist()
    ([3.0], [True, False])
    """
    k = dx.shape[1] + 1
    basis = np.concatenate([np.ones((len(dx), 1)), dx], axis=1)
    moments = np.empty((m, k, k))
    rhs = np.empty((m, k, f.shape[1]))
    for a in range(k):
        for b in range(a, k):
            moments[:, a, b] = moments[:, b, a] = np.bincount(owner, weight * basis[:, a] * basis[:, b], m)
        for c in range(f.shape[1]):
            rhs[:, a, c] = np.bincount(owner, weight * basis[:, a] * f[:, c], m)
    fitted = np.bincount(owner, minlength=m) >= k
    fitted[fitted] = np.linalg.cond(moments[fitted]) <= max_condition
    value = np.full((m, f.shape[1]), np.nan)
    if fitted.any():
        value[fitted] = np.linalg.solve(moments[fitted], rhs[fitted])[:, 0, :]
    return value, fitted


def points_on_line(start, end, n):
    """``n`` probe points evenly spaced from ``start`` to ``end`` (both included) [m].

    >>> points_on_line([0.0, 0.0], [1.0, 0.0], 3).tolist()
    [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]]
    """
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    return a + np.linspace(0.0, 1.0, int(n))[:, None] * (b - a)


def points_on_plane(origin, step_u, step_v, n_u, n_v):
    """Probe points of a plane grid: ``origin + i step_u + j step_v`` for i < n_u, j < n_v [m].

    The thesis's MeasureTool plane (101 x 101 points from (-0.08, -0.05, 0), spacing 1.4 mm by
    1 mm) is ``points_on_plane((-0.08, -0.05, 0), (1.4e-3, 0, 0), (0, 1e-3, 0), 101, 101)``.

    Returns
    -------
    numpy.ndarray, shape (n_u * n_v, len(origin))
        Points, i varying slowest [m].

    >>> points_on_plane([0, 0, 0], [1, 0, 0], [0, 2, 0], 2, 2).tolist()
    [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [1.0, 0.0, 0.0], [1.0, 2.0, 0.0]]
    """
    o, u, v = (np.asarray(a, dtype=float) for a in (origin, step_u, step_v))
    i, j = np.meshgrid(np.arange(int(n_u)), np.arange(int(n_v)), indexing="ij")
    return o + i.ravel()[:, None] * u + j.ravel()[:, None] * v


__all__ = ["MAX_CONDITION", "MIN_SHEPARD", "ProbeReading", "interpolate", "linear_fit", "neighbour_pairs", "points_on_line", "points_on_plane", "wendland"]
