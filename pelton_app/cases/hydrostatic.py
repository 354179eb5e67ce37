r"""Case ``hydrostatic``: water at rest in a tank, 2D and 3D.

A tank of width 0.4 m (0.4 m x 0.4 m in 3D) holds water 0.4 m deep, started at hydrostatic
density and left to settle for 1 s (about 17 acoustic periods 4H/c0, with c0 = 10 sqrt(2 g H)
= 28 m/s and artificial viscosity 0.05 in the scheme of :func:`pelton_app.cases.tank.physics`).
The pressure of every fluid particle is then compared with the exact solution

.. math::

    p(z) = \rho_0 g (H - z),

and the error is the relative L2 norm
:math:`\lVert p - \rho_0 g (H - z) \rVert_2 / \lVert \rho_0 g (H - z) \rVert_2` over the fluid
particles (:func:`analysis.metrics.hydrostatic_pressure_error`). Adami, Hu & Adams (2012) use
this tank to test their wall condition: spurious wall pressures show up as a wrong pressure
near the floor and walls, and as fluid drifting or penetrating the walls.

Checks reported beside the error:

* ``max_speed_m_s``: the largest fluid speed at the end; water at rest must not drift;
* ``max_displacement_m``: the largest distance of a fluid particle from its start [m];
* ``penetrating``: fluid particles below the floor or beyond a side wall (must be 0);
* ``removed``: particles that left the domain (must be 0);
* ``scatter``: particle-to-particle pressure noise about the layer means, over rho0 g H
  (:func:`analysis.metrics.pressure_scatter`).

At a fixed ratio h/dp the error does not vanish as dp -> 0. On a square lattice the SPH
gradient of a linear field with the Wendland C2 kernel at h = 1.7 dp is 0.9938 times the exact
one (the lattice sum of :math:`V_j (y_j - y_i) \partial W_{ij} / \partial y_i`; 0.9992 at
h = 2 dp), so the pressure gradient that balances gravity is about 0.6 % steeper than rho0 g; and a
weakly compressible column started at hydrostatic density weighs g H / (2 c0^2) = 0.25 % more
than rho0 g H (with c0 = 10 sqrt(2 g H)). Both are resolution-independent: the zeroth-order
truncation error of SPH sums at fixed h/dp (Quinlan, Basa & Lastiwka 2006) and the model's
compressibility.

References
----------
S. Adami, X. Y. Hu, N. A. Adams (2012). A generalized wall boundary condition for smoothed
particle hydrodynamics. J. Comput. Phys. 231, 7057-7075, doi:10.1016/j.jcp.2012.05.005.

N. J. Quinlan, M. Basa, M. Lastiwka (2006). Truncation error in mesh-free particle methods.
Int. J. Numer. Meth. Engng 66, 2064-2085, doi:10.1002/nme.1617.
"""

import math

import numpy as np

from pelton_app.cases import tank
from pelton_app.cases.acceptance import Acceptance, Check, count_zero, finite_number
from pelton_app.cases.case import Prepared, check_number, curve, curve_series, drive, layer_means
from pelton_app.cases.result import VerifyInputError, VerifyResult

NAME = "hydrostatic"
DEPTH = 0.4
"""Water depth H [m]."""
WIDTH = 0.4
"""Tank width (both horizontal directions in 3D) [m]."""
T_END = 1.0
"""Settling time before the pressure is compared [s]."""
ALPHA = 0.05
"""Artificial viscosity [-]: damps the acoustic waves of the start within the settling time."""
EXTENTS = ((DEPTH, "water depth"), (WIDTH, "tank width"))
"""Lengths [m] that dp must divide into whole particles, with their names."""
DIMS = (2, 3)
"""Space dimensions of the case; the first is the default."""
DEFAULT_DP = {2: 0.02, 3: 0.04}
"""Default particle spacing per dimension [m] (H/dp = 20 in 2D, 10 in 3D: under half a minute on
two CPU cores)."""
DP_SERIES = {2: (0.02, 0.01, 0.005), 3: (0.08, 0.04, 0.02)}
"""Spacings of the convergence study per dimension [m] (H/dp = 20, 40, 80 and 5, 10, 20)."""
PHYSICS = {}
"""The case's deviations from :class:`sph.Physics`' defaults: none (the tank takes the engine's
gravity, and its options the walls, c0 and alpha)."""
METRIC = "relative L2 error of fluid pressure against rho0 g (H - z) after settling"
REFERENCE = "exact hydrostatic pressure rho0 g (H - z); test of Adami, Hu & Adams (2012), J. Comput. Phys. 231, 7057"
SUMMARY = "water at rest in a tank (2D, 3D): pressure against rho0 g (H - z), drift, penetration"


COLUMNS = {
    "t_s": "simulated time [s]",
    "pressure_error": "relative L2 error of the fluid pressure against rho0 g (H - z) [-]",
    "max_speed_m_s": "largest fluid speed [m/s]",
    "max_displacement_m": "largest distance of a fluid particle from its start [m]",
}
"""Scalar columns of the time series (one row per write instant), with their units."""


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, t_end=T_END, alpha=ALPHA, c0_factor=None, physics=None, output_every=None):
    """Check the inputs and build the hydrostatic tank (:mod:`pelton_app.cases.case` protocol).

    Parameters
    ----------
    dp : float, optional
        Particle spacing [m]; must divide the depth 0.4 m. None takes :data:`DEFAULT_DP`.
    device : str, optional
        Warp device, ``"cpu"`` or ``"cuda[:N]"``.
    walls : {"adami", "dbc"}, optional
        Wall condition.
    dim : {2, 3}, optional
        Space dimension (default 2).
    t_end : float, optional
        Settling time [s].
    alpha : float, optional
        Artificial viscosity coefficient [-].
    c0_factor : float, optional
        Speed of sound over the expected maximum speed [-]; :class:`sph.Physics`' ``c0_factor``
        if None.
    physics : dict, optional
        Overrides of the scheme's Physics settings, e.g. ``{"shepard_every": 50,
        "density_diffusion": False}`` (:func:`pelton_app.cases.tank.physics_overrides`).
    output_every : float, optional
        Interval between write instants [s]; None writes once, at ``t_end`` (what
        ``pelton verify`` runs). The solver stops at each write instant, so another interval
        changes the time steps (and the last digits of the result).

    Returns
    -------
    Prepared
        Rows of :data:`COLUMNS`; its summary is that of :func:`run`.

    Raises
    ------
    VerifyInputError
        For an unusable dp, dim, wall condition, device, t_end, alpha, c0_factor, output
        interval or physics override.
    """
    from analysis import metrics

    dp, device, walls, dim = tank.check_case_inputs(dp, device, walls, dim, DIMS, DEFAULT_DP, EXTENTS)
    c0_factor = tank.check_c0_factor(c0_factor)
    overrides = tank.physics_overrides(physics)
    t_end = check_number("t_end", t_end, "s")
    alpha = check_number("alpha", alpha, "-", inclusive=True)
    output_every = t_end if output_every is None else check_number("output_every", output_every, "s")
    if output_every > t_end:
        raise VerifyInputError(f"output_every = {output_every:g} s is longer than the run, t_end = {t_end:g} s")

    g = tank.gravity(dim)
    scheme = tank.physics(walls, math.sqrt(2.0 * g * DEPTH), c0_factor, alpha, PHYSICS, overrides)
    rho0 = scheme.rho0
    layers = tank.wall_layers(scheme.h_over_dp)
    width = np.full(dim - 1, WIDTH)
    region_hi = np.append(width, DEPTH + layers * dp)
    fluid_hi = np.append(width, DEPTH)
    scene = tank.tank_scene(dim, dp, region_hi, np.zeros(dim), fluid_hi, DEPTH, scheme)

    def fluid_state(solver):
        f = solver.fields()
        x = f.position[f.fluid, :dim]
        start = scene.fluid_positions[f.pid[f.fluid], :dim]  # fluid particles have the first ids
        return f, x, start

    def sample(solver):
        f, x, start = fluid_state(solver)
        return {
            "t_s": solver.time,
            "pressure_error": metrics.hydrostatic_pressure_error(f.pressure[f.fluid], x[:, -1], DEPTH, rho0, g),
            "max_speed_m_s": float(np.linalg.norm(f.velocity[f.fluid], axis=1).max()),
            "max_displacement_m": float(np.linalg.norm(x - start, axis=1).max()),
        }

    def summarise(solver, series):
        f, x, start = fluid_state(solver)
        z = x[:, -1]
        p = f.pressure[f.fluid]
        error = metrics.hydrostatic_pressure_error(p, z, DEPTH, rho0, g)
        z_layer, p_layer = layer_means(z, p, dp)
        exact = rho0 * g * (DEPTH - z_layer)
        profile = curve(
            "pressure_profile", "Fluid pressure against height at the end", "z [m]", "p [Pa]",
            curve_series("SPH (layer means)", z_layer, p_layer, "points"),
            curve_series("rho0 g (H - z)", z_layer, exact, "line"),
        )
        return VerifyResult.of_run(
            NAME, METRIC, REFERENCE, error, solver, device, scene.n_fluid + scene.n_boundary,
            extras={
                "dim": dim,
                "walls": walls,
                "dp": dp,
                "t_end": t_end,
                "fluid_particles": int(scene.n_fluid),
                "max_speed_m_s": float(np.linalg.norm(f.velocity[f.fluid], axis=1).max()),
                "max_displacement_m": float(np.linalg.norm(x - start, axis=1).max()),
                "penetrating": metrics.penetration_count(x, np.zeros(dim), fluid_hi),
                "removed": solver.removed,
                "penetration_worst": solver.penetration_worst,
                "scatter": metrics.pressure_scatter(p, z, DEPTH, dp, rho0, g),
                "curves": [profile],
            },
        )

    settings = {"dp": dp, "dim": dim, "walls": walls, "device": device, "t_end": t_end, "alpha": alpha,
                "c0_factor": c0_factor, "physics": dict(physics or {}), "output_every": output_every}
    return Prepared(NAME, scene, scheme, t_end, output_every, sample, summarise, settings)


def run(dp=None, device="cpu", walls="adami", dim=None, *, t_end=T_END, alpha=ALPHA, c0_factor=None, physics=None):
    """Run the hydrostatic tank and compare its pressure with rho0 g (H - z).

    Parameters
    ----------
    dp, device, walls, dim, t_end, alpha, c0_factor, physics
        As for :func:`prepare`.

    Returns
    -------
    VerifyResult
        ``error`` is the relative L2 pressure error [-]; extras ``dim``, ``walls``, ``dp``,
        ``t_end``, ``fluid_particles``, ``max_speed_m_s``, ``max_displacement_m``,
        ``penetrating``, ``removed``, ``scatter`` and ``curves`` (the layer-mean pressure
        against height with the exact line).

    Raises
    ------
    VerifyInputError
        For an unusable input (see :func:`prepare`).
    sph.HealthError
        If the run becomes unstable.
    """
    return drive(prepare(dp, device, walls, dim, t_end=t_end, alpha=alpha, c0_factor=c0_factor, physics=physics), device)


ERROR_TOLERANCE = 0.05
"""Largest acceptable relative L2 pressure error against rho0 g (H - z) [-]: 5 % of the
hydrostatic head, a pressure field an engineer can read the load of a wall from."""
REST_SPEED = 0.05
"""Largest fluid speed at the end, in units of the gravity wave speed sqrt(g H) [-]: water at
rest that moves faster than 5 % of it carries a spurious flow."""


def checks(result, settings):
    """Checks of a finished ``hydrostatic`` run, beyond its error (:data:`ERROR_TOLERANCE`).

    * ``at rest``: fluid speed at the end <= :data:`REST_SPEED` sqrt(g H);
    * ``mass``: no particle removed from the closed tank;
    * ``penetration``: no fluid particle through a wall.

    Parameters
    ----------
    result : dict
        What :func:`run` returned (``VerifyResult.to_dict``).
    settings : dict
        The run's settings (unused: the bounds follow from the case's fixed depth).

    Returns
    -------
    list of pelton_app.cases.acceptance.Check
    """
    speed = finite_number(result.get("max_speed_m_s"))
    bound = REST_SPEED * math.sqrt(tank.gravity(int(result.get("dim", DIMS[0]))) * DEPTH)
    return [
        Check("at rest", speed, f"<= {bound:.3g} m/s", speed is not None and speed <= bound, "largest fluid speed at the end [m/s]"),
        count_zero("mass", result.get("removed"), "particles removed from the closed tank [-]"),
        count_zero("penetration", result.get("penetrating"), "fluid particles beyond a wall [-]"),
    ]


ACCEPTANCE = Acceptance(ERROR_TOLERANCE, checks)
"""How a finished run is judged (:mod:`pelton_app.stability`)."""
