r"""Outflow angle: the direction in which the main flow leaves a bucket.

The outflow angle is the deflection β of the water leaving the bucket from the jet direction,
the angle of the Euler momentum balance F = ρ Q V_j (1 − cos β) (thesis eq. 3.1.4), read from
the velocities of the particles crossing an exit gate past the lip. In a bucket section (the
x–y plane of :mod:`geometry.bucket`) it is measured in that plane: the velocity is projected on
it before the angle to the jet is taken, so that the sideways spreading of a 3D film along the
bucket does not count as deflection.

Stray particles — drops flung out early, slow spray — are excluded as the thesis's "few random
particles going out of the bucket earlier than the main flow" (§6.4.2.1) were: first those
slower than :data:`MIN_SPEED_FRACTION` of the median speed of the gate, then those whose angle
lies more than :data:`OUTLIER_MADS` scaled median absolute deviations from the median (a robust
outlier rule, Hampel 1974; the scaled MAD estimates the standard deviation of a normal sample).
The angle is the mean of the rest, its spread their standard deviation.

References
----------
F. R. Hampel (1974). The influence curve and its role in robust estimation. J. Am. Stat. Assoc.
69, 383-393.
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, §6.4.2.1 and table 6.4.2.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

MIN_SPEED_FRACTION = 0.5
"""Particles slower than this fraction of the gate's median speed are not main flow [-]."""
OUTLIER_MADS = 3.0
"""Particles farther than this many scaled MADs from the median angle are strays [-]."""
MAD_TO_SIGMA = 1.4826
"""Scale of the median absolute deviation to a normal standard deviation [-]."""


class Outflow(NamedTuple):
    """The outflow of one instant or window.

    Attributes
    ----------
    angle_deg : float
        Mean deflection β of the main flow from the jet direction [deg] (NaN if none left).
    spread_deg : float
        Standard deviation of β over the main-flow particles [deg].
    speed : float
        Mean speed of the main-flow particles in the measuring plane [m/s].
    used : int
        Main-flow particles.
    excluded : int
        Particles excluded as strays.
    """

    angle_deg: float
    spread_deg: float
    speed: float
    used: int
    excluded: int


def deflection_angle(velocity, jet_direction, plane_normal=None):
    """Angle between each velocity and the jet direction [deg], in [0, 180].

    Parameters
    ----------
    velocity : array_like, shape (n, 2) or (n, 3)
        Particle velocities [m/s].
    jet_direction : array_like
        Direction of the jet [-].
    plane_normal : array_like, optional
        Normal of the plane the velocities are projected on first (3D).

    Examples
    --------
    >>> deflection_angle([[0.0, 1.0], [1.0, 0.0]], [0.0, -1.0]).round(6).tolist()
    [180.0, 90.0]
    """
    v = np.atleast_2d(np.asarray(velocity, dtype=float))
    d = _width(jet_direction, v.shape[1])
    if plane_normal is not None:
        n = _width(plane_normal, v.shape[1])
        n = n / np.linalg.norm(n)
        v = v - (v @ n)[:, None] * n
    d = d / np.linalg.norm(d)
    along = v @ d
    across = np.linalg.norm(v - along[:, None] * d, axis=1)
    return np.degrees(np.arctan2(across, along))


def outflow_angle(velocity, jet_direction, plane_normal=None):
    """Outflow angle and spread of the particles leaving through an exit gate.

    Parameters
    ----------
    velocity : array_like, shape (n, 2) or (n, 3)
        Velocities of the particles in the gate [m/s].
    jet_direction : array_like
        Direction of the jet [-].
    plane_normal : array_like, optional
        Normal of the measuring plane (the bucket section) [-].

    Returns
    -------
    Outflow

    Examples
    --------
    A stream at 142° with two strays, one slow and one flung out at 90°:

    >>> beta = np.radians([141.0, 142.0, 143.0, 142.0, 142.5, 90.0, 142.0])
    >>> speed = np.array([19.0, 20.0, 19.5, 20.0, 19.8, 19.0, 2.0])
    >>> v = np.stack([speed * np.sin(beta), -speed * np.cos(beta)], axis=1)
    >>> o = outflow_angle(v, [0.0, -1.0])
    >>> round(o.angle_deg, 2), o.used, o.excluded
    (142.1, 5, 2)
    """
    v = np.atleast_2d(np.asarray(velocity, dtype=float))
    if v.size == 0:
        return Outflow(float("nan"), float("nan"), float("nan"), 0, 0)
    keep, beta = main_flow(v, jet_direction, plane_normal)
    speed = np.linalg.norm(_in_plane(v, plane_normal), axis=1)
    return Outflow(float(beta[keep].mean()), float(beta[keep].std()), float(speed[keep].mean()), int(keep.sum()), int((~keep).sum()))


def main_flow(velocity, jet_direction, plane_normal=None):
    """Which particles of a gate are main flow, and the deflection of each.

    First those slower than :data:`MIN_SPEED_FRACTION` of the median speed are left out, then
    those whose angle lies more than :data:`OUTLIER_MADS` scaled MADs from the median (module
    docs); speeds and angles are taken in the measuring plane.

    Parameters
    ----------
    velocity : array_like, shape (n, 2) or (n, 3)
        Velocities of the particles in the gate [m/s] (n > 0).
    jet_direction : array_like
        Direction of the jet [-].
    plane_normal : array_like, optional
        Normal of the measuring plane [-].

    Returns
    -------
    keep : numpy.ndarray of bool, shape (n,)
        Main-flow particles.
    beta : numpy.ndarray, shape (n,)
        Deflection from the jet direction of every particle [deg].
    """
    v = _in_plane(np.atleast_2d(np.asarray(velocity, dtype=float)), plane_normal)
    speed = np.linalg.norm(v, axis=1)
    keep = speed >= MIN_SPEED_FRACTION * np.median(speed)
    beta = deflection_angle(v, jet_direction)
    median = np.median(beta[keep])
    mad = MAD_TO_SIGMA * np.median(np.abs(beta[keep] - median))
    keep &= np.abs(beta - median) <= OUTLIER_MADS * max(mad, 1e-9)
    return keep, beta


def _in_plane(v, plane_normal):
    """Velocities projected on the plane of normal ``plane_normal`` (unchanged if None)."""
    if plane_normal is None:
        return v
    n = _width(plane_normal, v.shape[1])
    n = n / np.linalg.norm(n)
    return v - (v @ n)[:, None] * n


def _width(vector, n):
    """A direction cut or zero-padded to n components (2D vectors against 3-column fields)."""
    a = np.asarray(vector, dtype=float)[:n]
    return np.pad(a, (0, n - len(a)))


__all__ = ["Outflow", "deflection_angle", "main_flow", "outflow_angle"]
