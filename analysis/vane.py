r"""A jet turned by a fixed vane: the momentum balance, the outflow's speed and energy, and the
boundary-layer loss that real water would have.

Inviscid theory keeps the speed of the turned sheet (w₂ = w₁ = V) and gives the force on the vane
from the momentum balance of the control volume around it,

.. math:: \mathbf F = \rho Q (V - w_2 \cos\beta,\; -w_2 \sin\beta),

with β the deflection of the outflow from the jet (Furnes 2013, eq. 3.1.4, the bucket at rest);
its component along the jet is ρ Q V (1 − cos β) for w₂ = V.

A real water film loses momentum to the wall's boundary layer. A flat plate of wetted length L
under a stream of speed V takes the drag ½ ρ V² C_f L per unit width (Schlichting & Gersten 2017,
eqs. 2.15 and 21.12: C_f = 1.328 Re_L^{-1/2} laminar, Blasius; 0.074 Re_L^{-1/5} turbulent, for
5e5 < Re_L < 1e7), so a sheet of thickness b keeps

.. math:: w_2 / w_1 \approx 1 - C_f L / (2 b)

of its speed (its mass flow is kept, its momentum flux ρ V² b loses the drag). This is an
estimate of what the water itself loses: the curvature's pressure gradient and the sheet's
thinning are left out, and the transition is taken at Re_L = 5e5.

References
----------
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, §3.1.
H. Schlichting, K. Gersten (2017). Boundary-Layer Theory, 9th ed. Springer, chapters 2 and 21.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from analysis.outflow import main_flow

TRANSITION_REYNOLDS = 5.0e5
"""Plate Reynolds number V L / ν of the laminar-turbulent transition taken [-]."""


def momentum_force(rho, flow, speed, beta_deg, exit_speed=None):
    """Force on a fixed vane from the momentum balance [N] (per metre of span for a 2D flow).

    Parameters
    ----------
    rho : float
        Density [kg/m³].
    flow : float
        Volume flow Q [m³/s] (m²/s in 2D).
    speed : float
        Jet speed V [m/s].
    beta_deg : float
        Deflection of the outflow from the jet direction [deg].
    exit_speed : float, optional
        Mean outflow speed w₂ [m/s]; the jet speed if None (inviscid).

    Returns
    -------
    numpy.ndarray, shape (2,)
        Components along the jet and across it [N].

    Examples
    --------
    A jet turned right round pushes with twice its momentum flux:

    >>> [round(float(f), 6) for f in momentum_force(1000.0, 0.001, 20.0, 180.0)]
    [40.0, -0.0]
    """
    w2 = speed if exit_speed is None else exit_speed
    beta = math.radians(beta_deg)
    return rho * flow * np.array([speed - w2 * math.cos(beta), -w2 * math.sin(beta)])


def skin_friction(reynolds):
    """Mean skin-friction coefficient C_f of a flat plate at the plate Reynolds number [-].

    Laminar (Blasius) below :data:`TRANSITION_REYNOLDS`, turbulent above (Schlichting & Gersten 2017).

    Examples
    --------
    >>> round(skin_friction(1.0e5), 6), round(skin_friction(1.0e6), 6)
    (0.0042, 0.004669)
    """
    if not reynolds > 0.0:
        raise ValueError(f"plate Reynolds number must be > 0 (got {reynolds})")
    if reynolds < TRANSITION_REYNOLDS:
        return 1.328 / math.sqrt(reynolds)
    return 0.074 * reynolds ** -0.2


def boundary_layer_speed_ratio(speed, length, thickness, nu):
    """Speed ratio w₂/w₁ a water sheet keeps after a wetted length of wall (estimate) [-].

    Parameters
    ----------
    speed : float
        Sheet speed V [m/s].
    length : float
        Wetted length L along the wall [m].
    thickness : float
        Sheet thickness b [m].
    nu : float
        Kinematic viscosity [m²/s] (water at 20 °C: 1.0e-6, :func:`analysis.water.kinematic_viscosity`).

    Examples
    --------
    A 20 m/s sheet 5 mm thick over 10 cm of wall keeps about 96 % of its speed (turbulent, Re_L = 2e6):

    >>> round(boundary_layer_speed_ratio(20.0, 0.1, 0.005, 1.0e-6), 4)
    0.9594
    """
    cf = skin_friction(speed * length / nu)
    return 1.0 - cf * length / (2.0 * thickness)


class TurnedJet(NamedTuple):
    """The outflow of a vane at one instant or over a window.

    Attributes
    ----------
    angle_deg : float
        Mean deflection β from the jet direction, in the vane's plane [deg].
    spread_deg : float
        Its standard deviation over the main-flow particles [deg].
    speed_ratio : float
        Mean speed of the main flow over the jet speed, w₂/w₁ (all velocity components) [-].
    energy_ratio : float
        Mean squared speed over the jet's, the kinetic energy the outflow keeps [-].
    used : int
        Main-flow particles averaged.
    """

    angle_deg: float
    spread_deg: float
    speed_ratio: float
    energy_ratio: float
    used: int


def turned_jet(velocity, jet_speed, jet_direction, plane_normal=None):
    """The outflow of the particles in an exit gate against the jet that feeds the vane.

    Strays (slow spray, drops flung aside) are left out as in :func:`analysis.outflow.outflow_angle`.

    Parameters
    ----------
    velocity : array_like, shape (n, 2) or (n, 3)
        Velocities of the particles in the gate [m/s].
    jet_speed : float
        Speed of the jet [m/s].
    jet_direction : array_like
        Its direction [-].
    plane_normal : array_like, optional
        Normal of the vane's plane (3D): the angle is measured in that plane.

    Examples
    --------
    >>> v = 18.0 * np.array([[-np.cos(np.radians(15.0)), np.sin(np.radians(15.0))]] * 4)
    >>> t = turned_jet(v, 20.0, [1.0, 0.0])
    >>> round(t.angle_deg, 6), round(t.speed_ratio, 6), round(t.energy_ratio, 6)
    (165.0, 0.9, 0.81)
    """
    v = np.atleast_2d(np.asarray(velocity, dtype=float))
    if v.size == 0:
        return TurnedJet(float("nan"), float("nan"), float("nan"), float("nan"), 0)
    keep, beta = main_flow(v, jet_direction, plane_normal)
    speed = np.linalg.norm(v[keep], axis=1)
    return TurnedJet(float(beta[keep].mean()), float(beta[keep].std()), float(speed.mean() / jet_speed),
                     float(np.mean(speed**2) / jet_speed**2), int(keep.sum()))


__all__ = ["TRANSITION_REYNOLDS", "TurnedJet", "boundary_layer_speed_ratio", "momentum_force", "skin_friction", "turned_jet"]
