r"""Particle noise: how far each particle's velocity strays from the flow its neighbours carry.

A resolved SPH flow is smooth on the scale of the kernel: a particle's velocity lies close to the
linear fit of its neighbours' velocities at its position (the moving-least-squares fit of
Dilts 1999, the same weights as :func:`analysis.probes.interpolate`). What is left over is
particle noise: the acoustic and particle-disorder noise of a weakly compressible scheme that no
dissipation damps (Monaghan 1992; Antuono et al. 2010, who add density diffusion and keep an
artificial viscosity for it). A linear fit removes uniform flow and uniform shear, so the
residual of a resolved flow is of order h² times its curvature, and the residual's RMS over
the particles measures the noise.

References
----------
G. A. Dilts (1999). Moving-least-squares-particle hydrodynamics - I. Consistency and stability.
Int. J. Numer. Methods Eng. 44, 1115-1155.
J. J. Monaghan (1992). Smoothed particle hydrodynamics. Annu. Rev. Astron. Astrophys. 30,
543-574.
M. Antuono, A. Colagrossi, S. Marrone, D. Molteni (2010). Free-surface flows solved by means of
SPH schemes with numerical diffusive terms. Comput. Phys. Commun. 181, 532-549.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from analysis.probes import linear_fit, neighbour_pairs, wendland

SAMPLE = 20000
"""Particles the noise is measured on at most (a seeded random subset of larger sets) [-]."""
MAX_CONDITION = 1.0e6
"""Largest condition number of a particle's moment matrix for its fit to count [-]: a particle
whose neighbours lie on a line or a plane (a sheet one particle thick) has no linear fit."""


class Noise(NamedTuple):
    """Velocity noise of a particle set.

    Attributes
    ----------
    rms : float
        RMS over the fitted particles of |v_i - v_fit(x_i)| [m/s] (NaN if none could be fitted).
    fitted : int
        Particles with a linear fit (enough neighbours, not all on a line or plane) [-].
    sampled : int
        Particles examined [-].
    """

    rms: float
    fitted: int
    sampled: int


def velocity_noise(position, velocity, h, dim, *, sample=SAMPLE, seed=0):
    r"""RMS of the particles' velocities about the linear fit of their neighbours'.

    For each examined particle i, the weighted least-squares fit
    :math:`v(x) \approx a + B (x - x_i)` of the velocities of the other particles within the
    kernel support 2h (Wendland C2 weights) gives :math:`v_{fit}(x_i) = a`; the noise is the
    RMS of :math:`|v_i - a|`.

    Parameters
    ----------
    position, velocity : array_like, shape (n, 3) or (n, dim)
        Particle positions [m] and velocities [m/s] (the fluid's, say).
    h : float
        Smoothing length [m].
    dim : {2, 3}
        Space dimension.
    sample : int, optional
        Particles examined at most (:data:`SAMPLE`); their neighbours are taken from all.
    seed : int, optional
        Seed of the subset drawn when there are more particles than ``sample``.

    Returns
    -------
    Noise

    Examples
    --------
    A uniform shear on a lattice has no noise:

    >>> g = np.arange(10) * 0.1
    >>> x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    >>> v = np.stack([x[:, 1], 0 * x[:, 0], 0 * x[:, 0]], axis=1)
    >>> n = velocity_noise(x, v, 0.17, 3)
    >>> n.rms < 1e-12, n.fitted == n.sampled == 1000
    (True, True)
    """
    x = np.asarray(position, dtype=float)[:, :dim]
    v = np.asarray(velocity, dtype=float)[:, :dim]
    n = len(x)
    if n == 0:
        return Noise(float("nan"), 0, 0)
    chosen = np.arange(n) if n <= sample else np.sort(np.random.default_rng(seed).choice(n, sample, replace=False))
    m = len(chosen)
    owner, other = neighbour_pairs(x, x[chosen], 2.0 * h)
    keep = other != chosen[owner]
    owner, other = owner[keep], other[keep]
    dx = x[other] - x[chosen[owner]]
    fit, fitted = linear_fit(owner, dx, wendland(np.linalg.norm(dx, axis=1), h, dim), v[other], m, MAX_CONDITION)
    if not fitted.any():
        return Noise(float("nan"), 0, m)
    fit = fit[fitted]
    residual = np.linalg.norm(v[chosen[fitted]] - fit, axis=1)
    return Noise(float(np.sqrt(np.mean(residual**2))), int(fitted.sum()), m)
