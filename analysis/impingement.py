r"""A water jet striking a flat wall at right angles: the wall pressure and the water hammer.

The **wall-pressure profile** of a steady jet on an infinite plate. In 2D the exact one: the
free-streamline (hodograph) solution of an inviscid plane jet of width d. With
:math:`\omega = (u - iv)/U_0`, the complex potential
:math:`w = (U_0 d / \pi) \ln[(1 - \omega^2) / (1 + \omega^2)]` maps the quarter disc of the
hodograph onto the half flow (wall, axis and free surface are streamlines), and
:math:`dz = dw / (U_0 \omega)` gives along the wall, with q = u/U0,

.. math:: \frac{x}{d} = \frac{2}{\pi}\left(\operatorname{artanh} q + \arctan q\right),
          \qquad \frac{P_w}{P_s} = 1 - q^2,

whose integral is exactly rho U0^2 d (Milne-Thomson 1968, ch. XI; Gurevich 1965). The same
formula gives the axis pressure upstream of the plate. In 3D, where the axisymmetric problem
has no closed form, the Gaussian form of the impingement-region wall pressure that Beltaos &
Rajaratnam (1974, 1977) fitted to their measurements, :math:`P_w/P_s = \exp(-k (r/d)^2)`, with
k = 2 set by the momentum balance :math:`\int P_w 2\pi r\,dr = \rho U_0^2 \pi d^2/4` (their
fitted widths are for turbulent jets at a nozzle distance of several d, not for a short
laminar-core jet, so only the form is taken from them).

The **water hammer** of the jet's flat front on a rigid plate (:func:`tait_water_hammer`): the
contact is one-dimensional until relief arrives from the jet's edges, so the shock pressure of a
column stopped by a wall bounds the pressure of the whole impact (Joukowsky 1900; for the Tait
equation of state, Cole 1948).

References
----------
S. Beltaos, N. Rajaratnam (1974). Impinging circular turbulent jets. J. Hydraul. Div. ASCE 100
(HY10), 1313-1328. S. Beltaos, N. Rajaratnam (1977). Impingement of axisymmetric developing jets.
J. Hydraul. Res. 15(4), 311-326.
L. M. Milne-Thomson (1968). Theoretical Hydrodynamics, 5th ed. Macmillan, ch. XI (free
streamlines). M. I. Gurevich (1965). Theory of Jets in Ideal Fluids. Academic Press.
N. Joukowsky (1900). Über den hydraulischen Stoss in Wasserleitungsröhren. Mém. Acad. Imp. Sci.
St.-Pétersbourg 9(5). R. H. Cole (1948). Underwater Explosions. Princeton, ch. 2 (Tait equation).
"""

import math

import numpy as np


def wall_pressure_profile(r_over_d, dim):
    """Wall pressure P_w / P_s of a jet normal to an infinite plate (see the module docstring).

    Parameters
    ----------
    r_over_d : array_like
        Distance from the axis over the jet diameter (slot width in 2D) [-].
    dim : {2, 3}
        2: exact free-streamline solution of the plane jet; 3: the Gaussian of Beltaos &
        Rajaratnam's form with the width set by the momentum balance, exp(-2 (r/d)^2).

    Returns
    -------
    numpy.ndarray
        P_w / P_s [-].

    Examples
    --------
    Both integrate to the momentum flux, rho U0^2 d (2D) and rho U0^2 pi d^2 / 4 (3D), in units
    of P_s d = rho U0^2 d / 2 and P_s d^2:

    >>> x = np.linspace(0.0, 12.0, 240001)
    >>> round(float(2.0 * np.trapezoid(wall_pressure_profile(x, 2), x)), 3)
    2.0
    >>> round(float(np.trapezoid(2.0 * np.pi * x * wall_pressure_profile(x, 3), x) / (np.pi / 2.0)), 6)
    1.0
    """
    x = np.abs(np.asarray(r_over_d, dtype=float))
    if dim == 3:
        return np.exp(-2.0 * x**2)
    # invert x = (2/pi)(artanh q + arctan q) for q in [0, 1) by bisection (monotone in q)
    lo, hi = np.zeros_like(x), np.ones_like(x)
    for _ in range(60):
        q = 0.5 * (lo + hi)
        below = (2.0 / math.pi) * (np.arctanh(np.minimum(q, 1.0 - 1e-16)) + np.arctan(q)) < x
        lo, hi = np.where(below, q, lo), np.where(below, hi, q)
    q = 0.5 * (lo + hi)
    return 1.0 - q**2


def tait_water_hammer(c0_over_u, gamma=7.0):
    r"""Pressure behind the shock of a Tait fluid column of speed U stopped by a rigid wall.

    Mass and momentum across a shock running at s into the oncoming fluid (at rest behind it),
    with r = rho / rho0: :math:`\rho_0 (U + s) = \rho s` and :math:`p = \rho s U`, so
    :math:`p = \rho_0 U^2 r / (r - 1)`, equated with the Tait equation
    :math:`p = (\rho_0 c_0^2 / \gamma)(r^\gamma - 1)` (Cole 1948). For c0 >> U it tends to
    Joukowsky's :math:`\rho_0 c_0 U` (plus :math:`\rho_0 U^2 (\gamma + 1) / 4`).

    Parameters
    ----------
    c0_over_u : float
        Speed of sound over the impact speed, c0 / U [-].
    gamma : float, optional
        Tait exponent [-].

    Returns
    -------
    float
        p_h / (rho0 U^2) [-].

    Examples
    --------
    >>> round(tait_water_hammer(1000.0) - 1000.0, 1)
    2.0
    >>> round(tait_water_hammer(10.0), 2)
    11.99
    """
    from scipy.optimize import brentq

    k2 = c0_over_u**2 / gamma

    def residual(excess):  # excess = r - 1 > 0
        r = 1.0 + excess
        return k2 * (r**gamma - 1.0) * excess - r

    excess = brentq(residual, 1e-12, 10.0, xtol=1e-14)
    return (1.0 + excess) / excess
