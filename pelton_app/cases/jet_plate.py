r"""Case ``jet-plate``: a water jet impinging normally on a flat plate (2D, 3D).

The case of chapter 5 of the founding thesis (Furnes 2013, table 5.3.1): a jet of speed
U0 = 40 m/s and diameter d = 0.2 m, rho0 = 1000 kg/m^3, no gravity, whose front starts at the
gap L = 0.04 m = 0.2 d above a plate. The thesis let a pre-filled cylinder of water (length
2d) fall onto the plate, so its jet ran out after tU/L = 11; here the same column is pre-filled
and fed at its top by a buffer-zone inlet (:class:`sph.Inlet`), so the jet impinges steadily
for as long as the run lasts. Time is counted from the start, so the front reaches the plate at
tU/L = 1.

* **3D**: the thesis set-up, a round jet on a plate of 0.4 m x 0.4 m (2d x 2d), the inlet plane
  at 2d + L above the plate (the top of the thesis's cylinder).
* **2D**: a slot jet of width d on a plate 6d wide, the inlet plane at 3d + L above the plate.
  The slot needs the longer column and the wider plate: by the free-streamline solution
  (:mod:`analysis.impingement`),
  the axis pressure of a plane jet decays slowly upstream of the plate (0.31 p_s at 1.2 d,
  0.02 p_s at 2.2 d, 0.002 p_s at 3 d), and an inlet that imposes U0 and zero pressure at a
  plane where the jet should already have slowed down raises the stagnation pressure above
  1/2 rho U0^2 (by 0.3-0.4 p_s with the inlet at 1.2 d); and the plate pressure is still
  0.46 p_s at x = d, so a plate 2d wide carries only (4/pi) arctan(q(d)) = 0.81 of the
  momentum flux (0.9995 for the 6d plate).

In both, outlet planes at the plate's edges remove the water as it leaves the plate, and an
untracked rim of wall particles continues the plate's lattice beyond them, so that the water at
an edge keeps a complete wall support (in 3D the sheet at the corners is one or two particles
thick at d/dp = 10, and without the rim it dives round the edge under the plate).

Outputs (all at the write instants, every :data:`OUTPUT_DT` L/U0 as in the thesis):

* the **stagnation pressure** p_s(t) / (rho U0^2) against tU/L (theory 0.5, Bernoulli), read by
  a probe on the axis :data:`PROBE_HEIGHT` spacings above the plate surface: the kernel
  interpolation of the fluid pressure with the linear moving-least-squares correction and a
  Shepard completeness check (:func:`analysis.probes.interpolate`; an empty probe, before the
  jet arrives or while the water rebounds, reads NaN and is left out). By that solution,
  the exact pressure there is 1 - 0.6 % (d/dp = 10) to 1 - 0.04 % (d/dp = 40) of p_s. The pressure
  of the plate's surface-layer particles next to the axis (Adami walls: extrapolated from the
  fluid, half a spacing below the surface; DBC: their own equation of state) is reported
  beside it;
* the **error**, the thesis's metric: the mean absolute deviation of p_s from 1/2 rho U0^2 over
  the write instants of the window :data:`WINDOW` (tU/L from 20 to 40: the jet impinges, and the
  impact transient has decayed: a water hammer of rho c0 U0 = (2 c0 / U0) p_s at first
  contact, a rebound, then acoustic ringing of the weakly compressible jet that the artificial
  viscosity damps over some 10-20 L/U0; the thesis's own loop ran over tU/L 1.5-10, impact
  included, reported as ``thesis_window_error``), and ``scatter``, the standard deviation of
  p_s over the same window relative to 1/2 rho U0^2;
* the **wall pressure profile** P_w/P_s against r/d (x/d in 2D), the surface-layer wall pressure
  averaged over the window, against the reference :func:`analysis.impingement.wall_pressure_profile`;
* the **force** on the plate, averaged over the window, against the momentum flux rho Q U0;
* **penetration**: fluid particles below the plate surface (within its extent) at tU/L = 2, the
  thesis's count.

The reference profiles are the free-streamline solution of the plane jet (2D) and the
momentum-balanced Gaussian of Beltaos & Rajaratnam's form (3D),
:func:`analysis.impingement.wall_pressure_profile`.

Scheme: :class:`sph.Physics`' defaults (:func:`pelton_app.cases.tank.physics`) with
c0 = ``c0_factor`` U0 (the default 10; the thesis found c0/U0 between 5 and 10 best), artificial
viscosity :data:`ALPHA`, Adami or DBC walls, and no gravity (:data:`PHYSICS`).

References
----------
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, ch. 5.
S. Beltaos, N. Rajaratnam (1974). Impinging circular turbulent jets. J. Hydraul. Div. ASCE 100
(HY10), 1313-1328. S. Beltaos, N. Rajaratnam (1977). Impingement of axisymmetric developing jets.
J. Hydraul. Res. 15(4), 311-326.
L. M. Milne-Thomson (1968). Theoretical Hydrodynamics, 5th ed. Macmillan, ch. XI (free
streamlines). M. I. Gurevich (1965). Theory of Jets in Ideal Fluids. Academic Press.
D. Molteni, A. Colagrossi (2009). A simple procedure to improve the pressure evaluation in
hydrodynamic context using the SPH. Comput. Phys. Commun. 180, 861-872.
"""

import math

import numpy as np

from pelton_app.cases import tank
from pelton_app.cases.acceptance import Acceptance, Check, count_zero, finite_number
from pelton_app.cases.case import Prepared, check_number, curve, curve_series, drive, json_number
from pelton_app.cases.result import VerifyInputError, VerifyResult

NAME = "jet-plate"
SPEED = 40.0
"""Jet speed U0 [m/s] (thesis table 5.3.1)."""
DIAMETER = 0.2
"""Jet diameter (3D) or slot width (2D) d [m]."""
GAP = 0.04
"""Initial gap L between the jet front and the plate [m]."""
PLATE_WIDTH = {2: 6.0 * DIAMETER, 3: 2.0 * DIAMETER}
"""Plate width [m]: the thesis's 0.4 m square in 3D; 6d in 2D (see the module docstring)."""
COLUMN = {2: 3.0 * DIAMETER, 3: 2.0 * DIAMETER}
"""Length of the pre-filled jet column between the front and the inlet plane [m]."""
T_END = 40.0
"""Simulated time in units of L/U0 [-] (the thesis's plots run to tU/L = 15, its runs to 50)."""
OUTPUT_DT = 0.1
"""Write interval in units of L/U0 [-] (the thesis's 1e-4 s)."""
WINDOW = (20.0, 40.0)
"""Interval of tU/L over which the error, the scatter, the profile and the force are taken [-]:
the second half of the run, after the acoustic ringing of the impact has decayed (at d/dp = 40
it lasts to tU/L = 20: the artificial viscosity that damps it scales with h)."""
THESIS_WINDOW = (1.5, 10.0)
"""The interval of the thesis's own error loop (write instants 15-100 at 1e-4 s), impact
included; reported beside the error as ``thesis_window_error`` [-]."""
PROBE_HEIGHT = 1.0
"""Height of the stagnation-pressure probe above the plate surface, in particle spacings [-]."""
PENETRATION_TIME = 2.0
"""tU/L at which fluid particles below the plate surface are counted [-]."""
ALPHA = 0.1
"""Artificial viscosity coefficient [-] (the value of the DualSPHysics 5.4 comparison runs); it
also damps the acoustic ringing that the impact leaves in the weakly compressible jet."""
PHYSICS = {"gravity": (0.0, 0.0, 0.0), "integrator": "leapfrog"}
"""The case's deviations from :class:`sph.Physics`' defaults: no gravity (the thesis's set-up;
Bernoulli's p_s = rho U0^2 / 2 and the momentum flux rho Q U0 assume none) and the kick-drift-kick
leapfrog, one force evaluation a step (:mod:`sph.integrator`), which reaches the symplectic
scheme's error or a smaller one in 0.57-0.59 of its time at d/dp = 20 and 40 (2D;
docs/performance.md, "The two integrators")."""
PROFILE_BINS = 12
"""Bins of the wall pressure profile over 0 <= r/d < 1.2 (0 <= r/d < 1 in 3D) [-]."""
EXTENTS = ((DIAMETER, "jet diameter"),)
"""Lengths [m] that dp must divide into whole particles, with their names (the plate widths and
the columns are whole multiples of d; the gap L holds no particles and needs no division)."""
DIMS = (2, 3)
"""Space dimensions of the case; the first is the default."""
DEFAULT_DP = {2: DIAMETER / 20, 3: DIAMETER / 10}
"""Default particle spacing [m]: d/dp = 20 in 2D, 10 in 3D."""
DP_SERIES = {2: (DIAMETER / 10, DIAMETER / 20, DIAMETER / 40), 3: (DIAMETER / 5, DIAMETER / 10, DIAMETER / 20)}
"""Spacings of the convergence study [m]: d/dp = 10, 20, 40 (2D), 5, 10, 20 (3D)."""
METRIC = f"mean absolute deviation of the stagnation pressure from rho U0^2 / 2 over tU/L = {WINDOW[0]:g}-{WINDOW[1]:g}"
"""What ``error`` measures, over the full window; a run that ends inside it names the part it
reached (:func:`run_window`)."""
REFERENCE = "Bernoulli, p_s = rho U0^2 / 2; set-up of Furnes (2013), NTNU MSc thesis, ch. 5 (DualSPHysics v2 best: 8.5 %)"
SUMMARY = "jet on a flat plate (2D slot, 3D round jet): stagnation pressure, wall pressure, force, penetration"
QUANTITIES = {
    "t_s": ("s", False), "tU_L": ("", False), "p_stagnation_rhoU2": ("", False), "p_wall_rhoU2": ("", False),
    "plate_force_N": ("N", True), "fluid_particles": ("", False), "penetrating": ("", False), "penetration_depth_dp": ("", False),
    "dp": ("m", False), "mean_ratio": ("", False), "median_ratio": ("", False), "wall_mean_ratio": ("", False), "force_ratio": ("", False),
    "scatter": ("", False), "velocity_noise": ("", False),
}
"""Units of the columns and result keys (pint text) and which are per metre of span in 2D
(:mod:`pelton_app.presentation`)."""
HEADLINE = (
    ("mean_ratio", "stagnation pressure p_s / (ρ U0² / 2), window mean", 1.0, "Bernoulli"),
    ("wall_mean_ratio", "wall pressure at the axis / (ρ U0² / 2)", 1.0, "Bernoulli"),
    ("force_ratio", "plate force / jet momentum flux ρ Q U0", 1.0, "momentum balance"),
)
"""The rows the report opens with (:mod:`pelton_app.presentation`)."""
MAIN_CHART = "wall_pressure_profile"
TIME_UNIT = "L/U0"
"""Unit of ``t_end`` and ``output_every``: the time the jet takes to cross the gap L."""


def run_window(t_end):
    """The part of :data:`WINDOW` a run that ends at ``t_end`` [L/U0] averages over (tU/L).

    >>> run_window(30.0), run_window(50.0)
    ((20.0, 30.0), (20.0, 40.0))
    """
    return (WINDOW[0], min(WINDOW[1], float(t_end)))


NEAR_WALL_TOLERANCE = 0.25
"""Largest difference between the window-mean pressure of the plate's surface particles next to
the axis and of the fluid probe a spacing above them, in p_s [-]. The pressure is continuous at
a wall, and Adami walls, extrapolated from the fluid, keep it so to a few per cent; DBC walls,
whose particles repel the water across a gap of about h, read several p_s in the wall and a
fraction of p_s (or nothing) in the gap, and their stagnation pressure is then not an answer."""


def near_wall_warnings(probe_mean, wall_mean):
    """Why the stagnation pressure of a finished run cannot be trusted, in words (empty if it can).

    Parameters
    ----------
    probe_mean, wall_mean : float
        Window means of p_s / (rho U0^2 / 2) from the probe a spacing above the plate and from
        the plate's surface particles next to the axis (NaN where the probe read nothing) [-].

    Examples
    --------
    >>> near_wall_warnings(1.01, 1.02)
    []
    >>> near_wall_warnings(0.27, 8.1)[0][:60]
    'near-wall pressure not resolved: the wall reads 8.1 p_s, the'
    """
    if not np.isfinite(probe_mean):
        return ["near-wall pressure not resolved: the probe a spacing above the plate read no water over the window (the water stands off the wall, as DBC's repulsion keeps it)"]
    if np.isfinite(wall_mean) and abs(wall_mean - probe_mean) > NEAR_WALL_TOLERANCE:
        return [f"near-wall pressure not resolved: the wall reads {wall_mean:.2g} p_s, the water a spacing above it {probe_mean:.2g} p_s "
                f"(continuity allows {NEAR_WALL_TOLERANCE:g}; DBC's repulsion gap does this)"]
    return []


VELOCITY_NOISE_TOLERANCE = 0.07
"""Largest velocity noise of the fluid at the end of a 3D run, in U0 [-]: the RMS of the
particles' velocities about the linear fit of their neighbours' (:func:`analysis.noise.velocity_noise`).
Measured at d/dp = 10 over tU/L = 20-40: 0.038 U0 with alpha = 0.1 (error 0.045), 0.050 with
alpha = 0.02 (0.138), 0.092 with alpha = 0 (0.159: the stagnation pressure 16 % low, scatter 0.08,
nothing else in the run out of bounds). Without artificial viscosity the only dissipation is
delta-SPH's in the continuity equation, and the particles' acoustic noise goes undamped (Monaghan
1992; Antuono et al. 2010 keep an artificial viscosity beside their density diffusion for
it); the bound lies between the damped and the undamped runs. In 3D only, where it was measured
(the 2D section's alpha = 0 run was within tolerance, error 0.12)."""


def noise_warnings(noise_over_u0, dim):
    """Why a finished run's pressure is noise-dominated, in words (empty if it is not).

    Parameters
    ----------
    noise_over_u0 : float
        Velocity noise of the fluid over U0 (NaN if it could not be measured) [-].
    dim : {2, 3}
        Space dimension (the bound applies in 3D).

    Examples
    --------
    >>> noise_warnings(0.04, 3)
    []
    >>> noise_warnings(0.09, 3)[0][:53]
    'velocity noise 0.09 U0 exceeds 0.07 U0: the particles'
    """
    if dim != 3 or not np.isfinite(noise_over_u0) or noise_over_u0 <= VELOCITY_NOISE_TOLERANCE:
        return []
    return [f"velocity noise {noise_over_u0:.2g} U0 exceeds {VELOCITY_NOISE_TOLERANCE:g} U0: the particles' velocities scatter about the flow "
            "their neighbours carry, undamped acoustic noise (raise alpha); the stagnation pressure of such a run reads low"]


def penetration_warnings(most, deepest_dp, when_tU_L):
    """That fluid went below the plate surface during the run, in words (empty if none did).

    The thesis counted DBC's leaks through the plate at tU/L = 2 (``penetrating``). A finer
    Adami run leaks nothing but can have a few particles pushed past the surface, into the
    outer half-spacing of the plate's first particle layer, by the impact's water hammer
    (ρ U0 c0), and expelled again as the impact passes: the run is not silently wrong, but the
    user is told.

    Parameters
    ----------
    most : int
        Most fluid particles below the surface within the plate's extent at one write instant [-].
    deepest_dp : float
        Deepest of them over the run, in particle spacings [-].
    when_tU_L : float
        tU/L of the instant with the most [-].

    Examples
    --------
    >>> penetration_warnings(0, 0.0, 2.0)
    []
    >>> penetration_warnings(68, 0.46, 1.9)[0][:68]
    'fluid below the plate surface: 68 particles at tU/L = 1.9, up to 0.4'
    """
    if most <= 0:
        return []
    where = "past the plate's first particle layer (a leak)" if deepest_dp > 0.5 else "inside the outer half-spacing of the plate's first particle layer"
    return [f"fluid below the plate surface: {most} particles at tU/L = {when_tU_L:.2g}, up to {deepest_dp:.3g} dp deep, {where}: "
            "the wall is not a hard one under the impact"]


def wall_answer_warnings(physics):
    """Why the walls of ``physics`` (:class:`sph.Physics`) load a stagnation point wrongly, in
    words (empty if they do not).

    A wall limiter above the pairs' (``riemann.wall_limiter``, with ``wall_limiter_where =
    "always"``) answers the water closing on the wall with more than the water's pressure. In a
    stagnation flow the first layer approaches at u_n of order U0 dp / d, and the unlimited
    answer rho c0 u_n carries part of the plate's load that the water's pressure should: the
    stagnation pressure read 16-39 % below Bernoulli's with the plate's force right, in all six
    runs of the stability matrix (c0/U0 5-20, d/dp 10-20; docs/stability.md); with eta_w = 30,
    rho eta_w u_n^2, it read 0.09-0.13 low at d/dp = 20 and 0.31 at d/dp = 10. Kept to water in
    tension at the wall (``wall_limiter_where = "tension"``) it read as the limited walls.

    >>> from sph import Physics, RiemannSolver
    >>> wall_answer_warnings(Physics(c0=400.0, riemann=RiemannSolver(wall_limiter=1e30, wall_limiter_where="tension")))
    []
    >>> wall_answer_warnings(Physics(c0=400.0, riemann=RiemannSolver(wall_limiter=1e30)))[0].startswith("the walls answer")
    True
    """
    r = physics.riemann
    if r is None or r.wall != "normal" or r.wall_limiter is None or r.wall_limiter_where != "always" or r.wall_limiter <= r.limiter:
        return []
    return [f"the walls answer the water's approach with the full acoustic pressure (riemann.wall_limiter = {r.wall_limiter:g}): in a stagnation flow "
            "that carries part of the plate's load, and the stagnation pressure reads low (16-39 % measured); keep it to water in tension "
            "(wall_limiter_where = 'tension')"]


def plate_particles(dim, dp, width, layers):
    """Particles of the plate: ``layers`` layers beneath its top surface at height 0.

    Parameters
    ----------
    dim : {2, 3}
        Space dimension; the last axis is vertical.
    dp : float
        Particle spacing [m].
    width : float
        Plate width (side of the square in 3D), a whole number of dp [m].
    layers : int
        Layers beneath the surface.

    Returns
    -------
    positions : numpy.ndarray, shape (N, dim)
        Lattice sites at lateral (i + 1/2) dp - width / 2 and height -(k + 1/2) dp [m].
    normals : numpy.ndarray, shape (N, dim)
        Unit normals, pointing up into the fluid [-].
    """
    n = round(width / dp)
    lateral = (np.arange(n) + 0.5) * dp - 0.5 * width
    height = -(np.arange(layers) + 0.5) * dp
    grids = np.meshgrid(*([lateral] * (dim - 1)), height, indexing="ij")
    positions = np.stack([g.ravel() for g in grids], axis=1)
    normals = np.zeros_like(positions)
    normals[:, -1] = 1.0
    return positions, normals


def jet_scene(dim, dp, duration, speed, h_over_dp):
    """The scene of the case: the pre-filled jet column, its inlet and the plate.

    Parameters
    ----------
    dim : {2, 3}
        Space dimension; the jet runs down the last axis onto the plate surface at height 0.
    dp : float
        Particle spacing [m].
    duration : float
        Time the inlet runs [s].
    speed : float
        Jet speed U0 [m/s].
    h_over_dp : float
        Smoothing length over spacing of the run's physics [-]: the plate's layers cover the
        kernel support, and the inlet's buffer fits in the domain.

    Returns
    -------
    scene : sph.Scene
        Fluid column from the gap L up to the inlet plane at L + :data:`COLUMN`, moving at -U0,
        on the inlet's own cross-section lattice (same sites and volumes); the body ``"plate"``
        (body 0) and an untracked ``"rim"`` around it that gives the water at the edges a
        complete wall support; the inlet; outlet planes at the plate's edges (2 in 2D, 4 in
        3D), which remove the water as it leaves the plate.
    inlet : sph.Inlet
        The inlet (uniform profile U0).
    plate : numpy.ndarray, shape (N, dim)
        Positions of the plate particles, in the order of the body [m].
    """
    from sph import Inlet, Profile, Scene
    from sph.inlets import inlet_buffer

    d, L, U = DIAMETER, GAP, speed
    layers = tank.wall_layers(h_over_dp)
    up = np.zeros(dim)
    up[-1] = 1.0
    inlet_height = L + COLUMN[dim]
    inlet = Inlet(centre=tuple(inlet_height * up), direction=tuple(-up), diameter=d, profile=Profile.uniform(U))
    # the buffer layers of an inlet placed at the front are the column, stacked from L upwards
    front = Inlet(centre=tuple(L * up), direction=tuple(-up), diameter=d, profile=inlet.profile)
    column, _, site_volume = inlet_buffer(front, dim, dp, round(COLUMN[dim] / dp))
    plate, normals = plate_particles(dim, dp, PLATE_WIDTH[dim], layers)
    # the rim: the same lattice continued ``layers`` spacings beyond the edges, not part of the
    # plate's force; the water at an edge keeps a complete wall support beneath it (without
    # the rim, the 3D sheet, one or two particles thick at the corners, dives under the plate)
    wide, wide_normals = plate_particles(dim, dp, PLATE_WIDTH[dim] + 2 * layers * dp, layers)
    beyond = np.any(np.abs(wide[:, :-1]) > 0.5 * PLATE_WIDTH[dim], axis=1)
    half = 0.5 * PLATE_WIDTH[dim] + (2 * layers + 2) * dp
    # the inlet's buffer: ceil(2h / dp) + 1 layers above its plane (sph.Solver), and a margin
    buffer_top = inlet_height + tank.buffer_layers(h_over_dp) * dp
    lo = np.concatenate([np.full(dim - 1, -half), [-(layers + 2) * dp]])
    hi = np.concatenate([np.full(dim - 1, half), [buffer_top]])
    scene = Scene(dim=dim, dp=dp, domain_lo=tuple(lo), domain_hi=tuple(hi))
    scene.add_fluid(column[:, :dim], velocities=-U * up, volumes=np.full(len(column), site_volume))
    scene.add_body("plate", plate, normals)
    scene.add_body("rim", wide[beyond], wide_normals[beyond], track_force=False)
    scene.add_inlet(inlet, duration=duration)
    for axis in range(dim - 1):
        for side in (-1.0, 1.0):
            normal = np.zeros(dim)
            normal[axis] = side
            scene.add_outlet(tuple(0.5 * PLATE_WIDTH[dim] * normal), tuple(normal))
    return scene, inlet, plate


COLUMNS = {
    "t_s": "simulated time [s]",
    "tU_L": "time in units of L/U0 [-]",
    "p_stagnation_rhoU2": "probe pressure on the axis over rho U0^2 (Bernoulli: 0.5; NaN while the probe is empty) [-]",
    "p_wall_rhoU2": "pressure of the plate's surface particles next to the axis over rho U0^2 [-]",
    "plate_force_N": "force of the water on the plate along the jet, mean over the last write interval [N]",
    "fluid_particles": "fluid particles in the domain [-]",
    "penetrating": "fluid particles below the plate surface, within its extent [-]",
    "penetration_depth_dp": "deepest of them below the surface, in particle spacings (0 if none) [-]",
}
"""Scalar columns of the time series (one row per write instant), with their units. Each row also
holds the array ``surface_p_Ps``: the pressure of every surface-layer plate particle over 1/2 rho
U0^2, for the window-mean wall pressure profile."""


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, alpha=ALPHA, c0_factor=None, t_end=T_END, physics=None, jet_speed=SPEED, output_every=OUTPUT_DT):
    """Check the inputs and build the jet on the plate (:mod:`pelton_app.cases.case` protocol).

    Parameters
    ----------
    dp : float, optional
        Particle spacing [m]; must divide d = 0.2 m into at least 4. None takes
        :data:`DEFAULT_DP`.
    device : str, optional
        Warp device, ``"cpu"`` or ``"cuda[:N]"``.
    walls : {"adami", "dbc"}, optional
        Wall condition.
    dim : {2, 3}, optional
        Space dimension (2 if None).
    alpha : float, optional
        Artificial viscosity coefficient [-].
    c0_factor : float, optional
        Speed of sound over U0 [-]; :class:`sph.Physics`' ``c0_factor`` if None.
    t_end : float, optional
        Simulated time in units of L/U0 [-]; it must pass the start of :data:`WINDOW` (a run
        that ends before the end of the window takes the part of it that it reaches).
    physics : dict, optional
        Overrides of the scheme's settings, e.g. ``{"shepard_every": 50, "dbc_steps": 100,
        "density_diffusion": False}`` (:func:`pelton_app.cases.tank.physics_overrides`).
    jet_speed : float, optional
        Jet speed U0 [m/s] (the thesis's 40 m/s by default); c0 = ``c0_factor`` U0 and every
        time is in units of L/U0.
    output_every : float, optional
        Interval between write instants in units of L/U0 [-] (:data:`OUTPUT_DT`).

    Returns
    -------
    Prepared
        Rows of :data:`COLUMNS`; its summary is that of :func:`run`.

    Raises
    ------
    VerifyInputError
        For an unusable dp, dim, wall condition, device, alpha, c0_factor, jet speed, output
        interval or a t_end before the window.
    """
    from analysis.impingement import wall_pressure_profile
    from analysis.noise import velocity_noise
    from analysis.probes import interpolate
    from sph.inlets import volume_flow

    dp, device, walls, dim = tank.check_case_inputs(dp, device, walls, dim, DIMS, DEFAULT_DP, EXTENTS)
    c0_factor = tank.check_c0_factor(c0_factor)
    overrides = tank.physics_overrides(physics)
    alpha = check_number("alpha", alpha, "-", inclusive=True)
    U = check_number("jet_speed", jet_speed, "m/s")
    output_every = check_number("output_every", output_every, "L/U0")
    t_end = check_number("t_end", t_end, "L/U0")
    if t_end < WINDOW[0] + output_every:
        raise VerifyInputError(f"t_end = {t_end} L/U0 ends before the window tU/L = {WINDOW[0]:g}-{WINDOW[1]:g} starts")

    scheme = tank.physics(walls, U, c0_factor, alpha, PHYSICS, overrides)
    d, L, rho0 = DIAMETER, GAP, scheme.rho0
    time_unit = L / U
    scene, inlet, plate = jet_scene(dim, dp, t_end * time_unit, U, scheme.h_over_dp)
    c0 = scheme.speed_of_sound

    h = scheme.h_over_dp * dp
    probe_point = np.zeros(dim)
    probe_point[-1] = PROBE_HEIGHT * dp
    radius = np.linalg.norm(plate[:, :-1], axis=1)
    surface = plate[:, -1] > -dp
    at_axis = surface[surface] & (radius[surface] < 0.75 * dp)
    p_ref = 0.5 * rho0 * U**2

    def sample(solver):
        f = solver.fields()
        surface_p = f.pressure[f.kind == 0][surface] / p_ref
        x = f.position[f.fluid, :dim]
        over = np.all(np.abs(x[:, :-1]) < 0.5 * PLATE_WIDTH[dim], axis=1)
        t = solver.time
        loads = solver.body_loads()
        return {
            "t_s": t,
            "tU_L": t / time_unit,
            "p_stagnation_rhoU2": interpolate(f, [probe_point], h, "pressure").value[0] / p_ref / 2.0,
            "p_wall_rhoU2": surface_p[at_axis].mean() / 2.0,
            "plate_force_N": -loads.mean_force("plate", max(t - output_every * time_unit, 0.0), t)[dim - 1] if len(loads.time) else np.nan,
            "fluid_particles": len(x),
            "penetrating": np.count_nonzero(over & (x[:, -1] < 0.0)),
            "penetration_depth_dp": max(0.0, -float(x[over, -1].min(initial=0.0))) / dp,
            "surface_p_Ps": surface_p,
        }

    def summarise(solver, series):
        t = series.column("tU_L")
        ratio = series.column("p_stagnation_rhoU2") * 2.0
        surface_p = series.stack("surface_p_Ps")
        wall_ratio = surface_p[:, at_axis].mean(axis=1)
        window = _between(t, WINDOW)
        error, scatter, mean_ratio, median_ratio = _deviation(ratio[window])
        wall_error, wall_scatter, wall_mean, _ = _deviation(wall_ratio[window])
        thesis_error = _deviation(ratio[_between(t, THESIS_WINDOW)])[0]
        warnings = near_wall_warnings(mean_ratio, wall_mean)

        edges = np.linspace(0.0, 1.2 if dim == 2 else 1.0, PROFILE_BINS + 1)
        centres = 0.5 * (edges[1:] + edges[:-1])
        which = np.digitize(radius[surface] / d, edges) - 1
        mean_surface = surface_p[window].mean(axis=0) if window.any() else np.full(int(surface.sum()), np.nan)
        binned = [json_number(mean_surface[which == k].mean()) if np.any(which == k) else None for k in range(PROFILE_BINS)]
        reference = wall_pressure_profile(centres, dim)

        momentum = rho0 * volume_flow(inlet.profile, d, dim) * U
        force = -solver.body_loads().mean_force("plate", WINDOW[0] * time_unit, WINDOW[1] * time_unit)[dim - 1]
        reached = np.flatnonzero(t >= PENETRATION_TIME - 1e-9)
        count = int(series.column("penetrating")[reached[0]]) if len(reached) else None
        fluid = int(series.column("fluid_particles")[reached[0]]) if len(reached) else None
        final = solver.fields()
        noise = velocity_noise(final.position[final.fluid], final.velocity[final.fluid], h, dim).rms / U
        warnings += noise_warnings(noise, dim)
        below = series.column("penetrating")
        most_below, deepest = int(below.max(initial=0)), float(series.column("penetration_depth_dp").max(initial=0.0))
        warnings += penetration_warnings(most_below, deepest, float(t[np.argmax(below)]) if len(t) else math.nan)
        warnings += wall_answer_warnings(scheme)
        r_label = "x/d" if dim == 2 else "r/d"
        averaged = run_window(t_end)
        profile = curve(
            "wall_pressure_profile", f"Window-mean wall pressure against {r_label} (tU/L = {averaged[0]:g}-{averaged[1]:g})", f"{r_label} [-]", "P_w/P_s [-]",
            curve_series("SPH, plate surface particles", centres, [np.nan if v is None else v for v in binned], "points"),
            curve_series("free-streamline solution" if dim == 2 else "Gaussian exp(-2 (r/d)^2), momentum-matched", centres, reference, "line"),
        )
        metric = METRIC if averaged == WINDOW else METRIC.replace(f"{WINDOW[0]:g}-{WINDOW[1]:g}", f"{averaged[0]:g}-{averaged[1]:g}")
        return VerifyResult.of_run(
            NAME, metric, REFERENCE, error, solver, device, len(final.pid),
            extras={
                "dim": dim,
                "walls": walls,
                "dp": dp,
                "d_over_dp": round(d / dp),
                "c0_over_U0": c0_factor,
                "alpha": alpha,
                "window_tU_L": list(averaged),
                "scatter": scatter,
                "mean_ratio": mean_ratio,
                "median_ratio": median_ratio,
                "thesis_window_error": thesis_error,
                "wall_error": wall_error,
                "wall_scatter": wall_scatter,
                "wall_mean_ratio": wall_mean,
                "velocity_noise": json_number(noise),
                "warnings": warnings,
                "force_ratio": float(force / momentum),
                "penetrating": count,
                "penetrating_max": most_below,
                "penetration_depth_dp": deepest,
                "penetrating_fraction": None if count is None else count / max(fluid, 1),
                "fluid_particles": int(np.count_nonzero(final.fluid)),
                "removed": solver.removed,
                "penetration_worst": solver.penetration_worst,
                "stagnation": {
                    "tU_L": [float(v) for v in t],
                    "p_rhoU2": [json_number(v / 2.0) for v in ratio],
                    "p_wall_rhoU2": [json_number(v / 2.0) for v in wall_ratio],
                },
                "profile": {
                    "r_d": [float(c) for c in centres],
                    "Pw_Ps": binned,
                    "Pw_Ps_reference": [float(v) for v in reference],
                },
                "curves": [profile],
            },
        )

    settings = {"dp": dp, "dim": dim, "walls": walls, "device": device, "alpha": alpha, "c0_factor": c0_factor, "t_end": t_end,
                "physics": dict(physics or {}), "jet_speed": U, "output_every": output_every}
    return Prepared(NAME, scene, scheme, t_end * time_unit, output_every * time_unit, sample, summarise, settings)


def run(dp=None, device="cpu", walls="adami", dim=None, *, alpha=ALPHA, c0_factor=None, t_end=T_END, physics=None, jet_speed=SPEED):
    """Run the jet on the plate and compare its stagnation pressure with Bernoulli.

    Parameters
    ----------
    dp, device, walls, dim, alpha, c0_factor, t_end, physics, jet_speed
        As for :func:`prepare`.

    Returns
    -------
    VerifyResult
        ``error`` is the mean absolute deviation of p_s / (rho U0^2 / 2) from 1 over
        :data:`WINDOW` [-]; ``particles`` the live particles at
        the end (fluid, plate, inlet buffer). Extras: ``dim``, ``walls``, ``dp``,
        ``d_over_dp``, ``c0_over_U0``, ``alpha``, ``window_tU_L``, ``scatter`` (std of p_s over
        the window / (rho U0^2 / 2)), ``mean_ratio`` and ``median_ratio`` (of p_s / (rho U0^2 /
        2) over the window), ``thesis_window_error`` (the error over :data:`THESIS_WINDOW`),
        ``wall_error``, ``wall_scatter`` and ``wall_mean_ratio`` (the same for the pressure of
        the plate's surface-layer particles next to the axis), ``force_ratio`` (window-mean
        plate force / rho Q U0), ``penetrating`` (fluid particles below the plate surface at
        tU/L = 2) and ``penetrating_fraction`` (of the fluid then), ``fluid_particles`` (at the
        end), ``removed`` (left the domain), ``stagnation`` (``{"tU_L", "p_rhoU2",
        "p_wall_rhoU2"}``: p / (rho U0^2) of the probe and of the wall at every write instant,
        None where the probe is empty), ``profile`` (``{"r_d", "Pw_Ps", "Pw_Ps_reference"}``:
        the window-mean surface-layer wall pressure over 1/2 rho U0^2 in bins of r/d) and
        ``curves`` (that profile against the reference), ``velocity_noise`` (of the fluid at the
        end, over U0, :func:`analysis.noise.velocity_noise`) and ``warnings``
        (:func:`near_wall_warnings`, :func:`noise_warnings`).

    Raises
    ------
    VerifyInputError
        For an unusable input (see :func:`prepare`).
    sph.HealthError
        If the run becomes unstable.
    """
    return drive(prepare(dp, device, walls, dim, alpha=alpha, c0_factor=c0_factor, t_end=t_end, physics=physics, jet_speed=jet_speed), device)


def _between(t, interval):
    """Mask of the instants t within the closed interval [a, b] [-]."""
    return (t >= interval[0] - 1e-9) & (t <= interval[1] + 1e-9)



def _deviation(ratios):
    """(mean |r - 1|, std r, mean r, median r) over the non-empty readings r = p / p_s [-];
    NaN for all four when every probe in the interval read empty."""
    r = np.asarray(ratios, dtype=float)
    r = r[np.isfinite(r)]
    if len(r) == 0:
        return math.nan, math.nan, math.nan, math.nan
    return float(np.mean(np.abs(r - 1.0))), float(np.std(r)), float(np.mean(r)), float(np.median(r))


ERROR_TOLERANCE = 0.15
r"""Largest acceptable error (mean deviation of the stagnation pressure from Bernoulli) [-]: the
thesis's best DualSPHysics v2 run reached 0.085 and DualSPHysics 5.4 0.08-0.11 at d/dp = 20
(Furnes 2013, ch. 5); an answer further than 15 % from Bernoulli is not one an engineer could use."""
FORCE_TOLERANCE = 0.10
"""Largest relative deviation of the window-mean plate force from the momentum flux rho Q U0 [-]:
a jet turned through 90 degrees delivers exactly rho Q U0."""
PRESSURE_MARGIN = 2.0
"""Allowed overshoot of the water hammer p_h on the axis [-] (:func:`checks`)."""


def checks(result, settings):
    r"""Checks of a finished ``jet-plate`` run, beyond its error (:data:`ERROR_TOLERANCE`).

    * ``force``: the window-mean plate force within :data:`FORCE_TOLERANCE` of rho Q U0;
    * ``mass``: fluid created by the inlet, (fluid at the end + removed - fluid at the start)
      particle masses, against rho0 Q t_end, within one lattice layer of the cross-section
      (the inlet creates whole layers); particles that vanish uncounted or an inlet that stops
      delivering show up here;
    * ``pressure``: the probe and axis-wall pressures at every write instant within
      :data:`PRESSURE_MARGIN` p_h, where p_h is the water hammer of the jet's flat front on a
      rigid plate for the Tait fluid (:func:`analysis.impingement.tait_water_hammer`;
      Joukowsky's rho0 c0 U0 for c0 >> U0): the contact is one-dimensional until relief
      arrives from the jet's edges, which only lowers the pressure, so nothing in the flow can
      compress the water further, nor stretch it further on the rebound from the free surface
      (which inverts the wave). The discrete impact of a lattice front overshoots p_h (an
      artificial viscosity alpha = 0.1 is far below the alpha ~ 1 that captures a shock without
      ringing); the check flags a pressure beyond twice the physical bound, the "p >> rho c0 U"
      of a non-physical run;
    * ``penetration``: no fluid particle below the plate surface at tU/L = 2 (the thesis's
      count; the engine's health check stops a run only for fluid a spacing deep in a wall).

    Parameters
    ----------
    result : dict
        What :func:`run` returned (``VerifyResult.to_dict``).
    settings : dict
        The run's settings (``t_end``, ``jet_speed``, ``physics.gamma`` where set).

    Returns
    -------
    list of pelton_app.cases.acceptance.Check
    """
    from analysis.impingement import tait_water_hammer
    from sph.inlets import volume_flow

    out = []
    force = finite_number(result.get("force_ratio"))
    out.append(Check("force", force, "within 10 % of 1", force is not None and abs(force - 1.0) <= FORCE_TOLERANCE, "window-mean plate force / rho Q U0 [-]"))

    dim, dp = int(result["dim"]), float(result["dp"])
    speed = float(settings.get("jet_speed", SPEED))
    duration = float(settings.get("t_end", T_END)) * GAP / speed
    scene, inlet, _ = jet_scene(dim, dp, duration, speed, float(tank.run_physics_setting(settings, "h_over_dp")))
    rho0 = float(tank.run_physics_setting(settings, "rho0"))
    site_mass = rho0 * float(scene.fluid_volumes[0])
    created = (int(result["fluid_particles"]) + int(result["removed"]) - scene.n_fluid) * site_mass
    inflow = rho0 * volume_flow(inlet.profile, inlet.diameter, dim) * duration
    layer = rho0 * volume_flow(inlet.profile, inlet.diameter, dim) * dp / max(inlet.profile.v)
    imbalance = float((created - inflow) / inflow)
    out.append(Check("mass", imbalance, f"|.| <= {layer / inflow:.3g} (one layer)", abs(created - inflow) <= layer * (1.0 + 1e-9),
                     "(fluid created by the inlet - rho0 Q t) / (rho0 Q t) [-]"))

    gamma = float(tank.run_physics_setting(settings, "gamma"))
    hammer = tait_water_hammer(float(result["c0_over_U0"]), gamma)
    series = result.get("stagnation", {})
    readings = [v for name in ("p_rhoU2", "p_wall_rhoU2") for v in series.get(name, []) if finite_number(v) is not None]
    worst = max(readings, key=abs) / hammer if readings else None
    out.append(Check("pressure", worst, f"|.| <= {PRESSURE_MARGIN:g}", worst is not None and abs(worst) <= PRESSURE_MARGIN,
                     "largest |p| on the axis (probe and wall) / Tait water hammer p_h [-]"))
    out.append(count_zero("penetration", result.get("penetrating"), "fluid particles below the plate surface at tU/L = 2 [-]"))
    return out


def stored_near_wall_warnings(result):
    """:func:`near_wall_warnings` of a stored result (none for a result without the probe's mean)."""
    if "mean_ratio" not in result:
        return []
    probe, wall = finite_number(result.get("mean_ratio")), finite_number(result.get("wall_mean_ratio"))
    return near_wall_warnings(math.nan if probe is None else probe, math.nan if wall is None else wall)


ACCEPTANCE = Acceptance(ERROR_TOLERANCE, checks, stored_near_wall_warnings)
"""How a finished run is judged (:mod:`pelton_app.stability`)."""
