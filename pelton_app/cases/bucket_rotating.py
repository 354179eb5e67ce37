r"""Case ``bucket-rotating``: buckets on the pitch circle under a jet; torque and efficiency.

What the founding thesis proposed and did not do (§9.4.1): a bucket in circular motion under a
jet, its torque and hydraulic efficiency from the flow, against the Euler turbine equation.
The bucket is a preset of :mod:`geometry.bucket` (the double cup by default), the jet of
diameter d_j and speed V_j comes through a buffer-zone inlet, the runner turns at the constant
ω = φ V_j / R of the speed ratio φ = u / V_j on the pitch radius R = D / 2 (or at a given rpm).
Walls and scheme as in :mod:`pelton_app.cases.bucket_static` (Adami walls, free-slip for the
artificial viscosity, pushing only); no gravity (g d_j / V_j² ~ 1e-3).

* **3D**: the bucket (and in case ``runner`` the buckets before and after it, a sector of the
  runner with the others absent) turning about the runner axis at constant ω. The runner axis
  is the bucket-frame x axis through (0, 0, −R) (:mod:`geometry.bucket`: x across the width —
  axial —, z along the bucket length — radial —), the jet runs along −y on the line x = z = 0,
  tangent to the pitch circle. A bucket starts just clear of the jet, upstream, turns through
  it and leaves it; its torque is integrated over this **passage**. With
  ``symmetry_plane=True`` only the half x > 0 is simulated, the splitter plane x = 0 — which
  holds the jet and is normal to the runner axis, so that the rotation maps it onto itself — a
  mirror (:mod:`sph.mirror`).
* **2D**: the bucket section, whose plane holds the jet and the runner axis, so that the pitch
  circle is a straight line in it: the section translates along the jet at u, as a runner's
  bucket does at the instant its splitter crosses the jet axis (R → ∞, the moving vane of the
  textbooks). Its torque is R times its force along the jet about an axis R away.

Torque, power and efficiency (:mod:`analysis.torque`):

* the **body torque**: the engine's torque of the water on the buckets about the runner axis.
  3D: the mean runner torque is the torque of one bucket integrated over its whole passage and
  divided by the bucket period τ = 2π / (z ω) (superposition of identical, time-shifted
  passages; with a single bucket it counts all the water the bucket catches, with a sector
  the middle bucket's share, cut off by its neighbours as in the runner). 2D: the window mean
  of the force, times R; a moving vane takes in the relative flow Q_R = A (V_j − u), a runner the
  whole jet Q at the same specific work (every particle is caught by some bucket), so the
  runner's power is that of the vane times Q / Q_R;
* **power** P = T ω, the **hydraulic efficiency** η = P / (½ ρ ∫ V³ dA), the jet's kinetic power
  (½ ρ Q V_j² for a uniform jet), and against ρ g Q H with the nozzle coefficient C_v when a head
  is given by C_v (η_H = η C_v²);
* the **momentum-balance torque**: the angular-momentum balance of the particles in a control
  volume around the bucket(s) between consecutive write instants
  (:func:`analysis.torque.momentum_balance_torque`, Euler's T = ρ Q (r₁V_t1 − r₂V_t2) evaluated on
  the particles, Anagnostopoulos & Papantonis 2012), averaged over the same window as the body
  torque; ``torque_balance_difference`` is their relative difference;
* the **relative outflow**: angle β and speed w₂ of the water leaving the bucket, in the
  bucket's frame (velocities less the bucket's), from the particles crossing gates just past
  the lips (:mod:`analysis.outflow`), and the Euler efficiency with that β,
  η = 2 (1 − cos β) φ (1 − φ) (thesis eq. 3.1.6 with C_v = 1, φ on V_j), and with the design β.

References
----------
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, §3.1 and §9.4.1.
J. S. Anagnostopoulos, D. E. Papantonis (2012). A fast Lagrangian simulation method for flow
analysis and runner design in Pelton turbines. J. Hydrodynamics 24, 930-941.
S. L. Dixon, C. A. Hall (2014). Fluid Mechanics and Thermodynamics of Turbomachinery, 7th ed.
Butterworth-Heinemann, ch. 9 (the Pelton wheel's bucket friction factor k = w2 / w1).
Z. Zhang (2016). Pelton Wheels: Fundamentals and Applications. Springer (the moving-vane and
runner flow rates, ch. 3).
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np

from pelton_app.cases import bucket_scene, bucket_static, tank
from pelton_app.cases.acceptance import Acceptance, Check, finite_number, stored_warnings
from pelton_app.cases.case import Prepared, drive, json_number
from pelton_app.cases.result import VerifyInputError, VerifyResult

NAME = "bucket-rotating"
JET_DIAMETER = 0.037
"""Default jet diameter d_j [m] (the thesis's rig)."""
JET_SPEED = 20.0
"""Default jet speed V_j [m/s]."""
PHI = 0.47
"""Default speed ratio φ = u / V_j [-]: φ = u / √(2gH) on the jet's own velocity head
(:func:`analysis.turbine.jet_speed_ratio`; Euler's optimum there is 0.5), a little below it as
built runners run."""
PITCH_RATIO = 20.0
"""Default pitch diameter over jet diameter D / d_j [-] (within the 8-30 of built runners)."""
ALPHA = 0.1
"""Artificial viscosity coefficient [-]."""
PHYSICS = {**bucket_scene.WALL_SETTINGS, "gravity": (0.0, 0.0, 0.0), "integrator": "leapfrog"}
"""The case's deviations from :class:`sph.Physics`' defaults: the bucket walls
(:data:`pelton_app.cases.bucket_scene.WALL_SETTINGS`), no gravity (Euler's turbine
equation, the reference, takes none) and the kick-drift-kick leapfrog, one force evaluation a
step (:mod:`sph.integrator`): on the 2D section at d_j/dp = 20 and the 3D runner sector at
d_j/dp = 6 it gives the symplectic scheme's efficiency within 0.011 in 0.37 and 0.61 of its
time (docs/performance.md, "The two integrators")."""
OUTPUT_DT = 5e-4
"""Write interval [s]."""
DIMS = (2, 3)
"""Space dimensions; the first is the default."""
DEFAULT_DP = {2: JET_DIAMETER / 20, 3: JET_DIAMETER / 10}
"""Default particle spacing [m]."""
DP_SERIES = {2: (JET_DIAMETER / 10, JET_DIAMETER / 20, JET_DIAMETER / 40), 3: (JET_DIAMETER / 10, JET_DIAMETER / 15, JET_DIAMETER / 20)}
"""Spacings of the convergence study [m]."""
EXTENTS = ()
"""No length must be a whole number of spacings."""
MIN_ACROSS = 6
"""Fewest particles across the jet [-]."""
RELATIVE_PASSES = 8.0
"""2D: simulated time in jet-diameter transits at the relative speed, 8 d_j / (V_j - u) [-],
the second half being the window."""
FREE_JET = 3.0
"""2D: the control volume's top lies this many d_j above the splitter tip, the inlet one d_j
higher [-]: the axis pressure of a plane jet striking a wall decays slowly upstream (0.31 p_s at
1.2 d_j, 0.02 p_s at 2.2 d_j, 0.002 p_s at 3 d_j, :mod:`pelton_app.cases.jet_plate`), and the
momentum balance holds only where the water it lets in flies freely, at zero pressure (with the
top at 0.7 d_j the two torques differed by 25 %)."""
CV_MARGIN = 2.0
"""The control volume of the momentum balance reaches this many spacings beyond the buckets'
kernel support (2 h beyond their particles), so that no water outside it touches a bucket [-]."""
CLEARANCE = 2.0
"""3D: a bucket starts this many spacings clear of the jet [-]."""
RELATIVE_SPEED_FLOOR = 0.6
"""Least relative outflow speed w2 / w1 of a bucket flow the case vouches for [-]. The bucket
friction factor k = w2 / w1 of Pelton theory is 0.8-0.98 in the textbooks' worked runners (Dixon
& Hall 2014, §9 on the Pelton wheel); below 0.6 the water has lost two thirds of its relative
kinetic energy in the bucket, which no bucket does: the film is too few particles thick and the
artificial viscosity and the walls brake it (3D at d_j/dp = 8: w2 / w1 = 0.24; 2D at d_j/dp =
10 and 20: 0.77 and 0.84)."""
COLUMNS = {
    "t_s": "simulated time [s]",
    "torque_Nm": "body torque of the water on the bucket(s) about the runner axis, mean over the last write interval [N m] (2D: per metre)",
    "torque_balance_Nm": "momentum-balance torque over the last write interval (NaN at the first instant) [N m] (2D: per metre)",
    "outflow_angle_deg": "relative outflow angle of the (middle) bucket's main outflow [deg]",
    "outflow_speed_m_s": "relative outflow speed w2 in the section plane [m/s]",
    "outflow_speed_3d_m_s": "relative outflow speed w2 of the same water with its component along the bucket's length (3D; the section plane's in 2D) [m/s]",
    "outflow_flux_m_s": "sum over the main-flow particles in the gates of their speed through the gate, w . e: their flow through it in particles times gate lengths per second [m/s]",
    "outflow_angle_flux_deg": "relative outflow angle of the main outflow, each particle weighted by its flow through the gate [deg]",
    "outflow_speed_flux_m_s": "relative outflow speed (full, 3D) of the main outflow, each particle weighted by its flow through the gate [m/s]",
    "outflow_particles": "main-flow particles in the exit gates [-]",
    "fluid_particles": "fluid particles in the domain [-]",
}
METRIC = ("relative deviation of the SPH hydraulic efficiency from Euler's 2 (1 - cos beta) phi (1 - phi) with the measured relative outflow angle "
          "(phi = 0, held still: of the torque from R M (1 - cos beta))")
REFERENCE = "Euler turbine equation (Furnes 2013, NTNU MSc thesis, §3.1, eq. 3.1.6) with the simulated relative outflow angle"
SUMMARY = "buckets on the pitch circle under a jet (2D moving section, 3D rotating bucket): torque, power, efficiency vs Euler, two torque estimates"
QUANTITIES = {
    "t_s": ("s", False), "torque_Nm": ("N*m", True), "torque_balance_Nm": ("N*m", True), "outflow_angle_deg": ("deg", False),
    "outflow_speed_m_s": ("m/s", False), "outflow_speed_3d_m_s": ("m/s", False), "outflow_flux_m_s": ("m/s", False),
    "outflow_angle_flux_deg": ("deg", False), "outflow_speed_flux_m_s": ("m/s", False), "outflow_particles": ("", False), "fluid_particles": ("", False),
    "dp": ("m", False), "phi": ("", False), "jet_speed_m_s": ("m/s", False), "jet_diameter_m": ("m", False), "pitch_diameter_m": ("m", False),
    "omega_rad_s": ("rad/s", False), "speed_rpm": ("rpm", False), "torque_nm": ("N*m", True), "torque_momentum_theory_nm": ("N*m", True),
    "power_w": ("W", True), "jet_power_w": ("W", True), "efficiency": ("", False), "torque_body_nm": ("N*m", True),
    "torque_balance_nm": ("N*m", True), "torque_balance_difference": ("", False), "relative_speed_ratio": ("", False), "relative_speed_ratio_3d": ("", False), "relative_speed_ratio_flux": ("", False), "outflow_angle_flux_deg_mean": ("deg", False),
    "euler_efficiency": ("", False), "euler_efficiency_design": ("", False), "design_exit_angle_deg": ("deg", False),
}
"""Units of the columns and result keys (pint text) and which are per metre of span in 2D
(:mod:`pelton_app.presentation`)."""
HEADLINE = (
    ("efficiency", "hydraulic efficiency η", "euler_efficiency", "Euler, eq. 3.1.6, with the simulated β"),
    ("efficiency", "hydraulic efficiency η", "euler_efficiency_design", "Euler, eq. 3.1.6, with the design β"),
    ("torque_nm", "runner torque T", "torque_balance_nm", "momentum balance of the control volume"),
    ("power_w", "power P = T ω", None, ""),
    ("phi", "speed ratio φ = u / V_j", None, ""),
    ("speed_rpm", "runner speed", None, ""),
    ("outflow_angle_deg", "relative outflow angle β", "design_exit_angle_deg", "the bucket's design exit angle"),
)
"""The rows the report opens with (:mod:`pelton_app.presentation`)."""
MAIN_CHART = "torque"
SECTION_NOTICE = ("2D section: the bucket section translating along the jet (a moving vane, R → ∞) checks the scheme's machinery, not the "
                  "3D bucket's torque or efficiency: its water cannot leave sideways round the double cup as a bucket's does, and its film "
                  "stays as thick as the jet; the runner's figures come from a 3D runner sector (resolution.dim = 3, geometry.sector = 3)")
"""The notice of every 2D run's result."""
OUTFLOW_TOLERANCE = 10.0
"""Largest distance of the relative outflow angle from the bucket's design exit angle before
the case says so [deg], as the static bucket's from the observed angle
(:data:`pelton_app.cases.bucket_static.OUTFLOW_TOLERANCE`)."""


def plausibility_warnings(phi, efficiency, euler_design, beta, design_beta):
    """How far a finished run is from the design theory, in words (empty when it is near it).

    Unlike ``warnings`` (:func:`torque_warnings`: why the torque is not the scheme's answer)
    these say that the answer is not what the designed bucket does; they do not classify a run.

    Parameters
    ----------
    phi : float
        Speed ratio u / V_j [-].
    efficiency, euler_design : float
        The run's hydraulic efficiency and Euler's with the design β [-].
    beta, design_beta : float
        The run's relative outflow angle and the bucket's design exit angle [deg].

    Examples
    --------
    >>> plausibility_warnings(0.47, 0.9, 0.98, 165.0, 170.0)
    []
    >>> [w.split(":")[0] for w in plausibility_warnings(0.47, 0.64, 0.98, 120.0, 170.0)]
    ['efficiency far from the design theory', 'outflow angle far from the design']
    """
    said = []
    if 0.0 < phi < 1.0 and math.isfinite(efficiency) and euler_design > 0.0 and abs(efficiency / euler_design - 1.0) > EFFICIENCY_TOLERANCE:
        said.append(f"efficiency far from the design theory: η = {efficiency:.3g} is {100.0 * (efficiency / euler_design - 1.0):+.0f} % from Euler's "
                    f"{euler_design:.3g} with the bucket's design β = {design_beta:g}° at φ = {phi:.3g} (eq. 3.1.6), more than "
                    f"{100.0 * EFFICIENCY_TOLERANCE:g} %")
    if beta is not None and math.isfinite(beta) and abs(beta - design_beta) > OUTFLOW_TOLERANCE:
        said.append(f"outflow angle far from the design: the water leaves at β = {beta:.1f}°, {beta - design_beta:+.1f}° from the bucket's "
                    f"design exit angle {design_beta:g}°, more than {OUTFLOW_TOLERANCE:g}°")
    return said


def torque_warnings(relative_speed_ratio, dj_over_dp, dim=2, sector=1):
    """Why a finished run's torque cannot be trusted, in words (empty if it can).

    Parameters
    ----------
    relative_speed_ratio : float or None
        Relative outflow speed over the relative inflow speed, w2 / w1 [-] (None at runaway,
        where no water is caught).
    dj_over_dp : float
        Particles across the jet [-].
    dim, sector : int, optional
        Space dimension and buckets simulated: a single 3D bucket catches, over its passage, the
        water its neighbours would have shadowed (measured η = 0.83 at φ = 0.47 against Euler's
        0.55), so its torque is not the runner's (the case ``runner`` simulates a sector).

    Examples
    --------
    >>> torque_warnings(0.84, 20.0)
    []
    >>> torque_warnings(0.24, 8.0)[0][:58]
    'film under-resolved: the water leaves the bucket at w2/w1 '
    >>> torque_warnings(0.84, 20.0, dim=3)[0][:48]
    'single bucket: with no neighbours to shadow it, '
    """
    said = []
    if dim == 3 and sector < 2:
        said.append("single bucket: with no neighbours to shadow it, it catches more of the jet over its passage than a runner's bucket does, "
                    "so its torque overstates the runner's (simulate a sector: sector >= 3, the case runner)")
    if relative_speed_ratio is None or not math.isfinite(relative_speed_ratio) or relative_speed_ratio >= RELATIVE_SPEED_FLOOR:
        return said
    return said + [f"film under-resolved: the water leaves the bucket at w2/w1 = {relative_speed_ratio:.2f} of its relative speed (a bucket keeps 0.8-0.98; "
            f"below {RELATIVE_SPEED_FLOOR:g} the film is too few particles thick at d_j/dp = {dj_over_dp:.3g}): refine dp"]


def check_inputs(dp, device, walls, dim, phi, jet_speed, jet_diameter, pitch_ratio, sector):
    """Validate the common inputs of the rotating cases; returns ``(dp, device, walls, dim)``."""
    dim = tank.check_dim(dim, DIMS)
    device, walls = tank.check_device(device), tank.check_walls(walls)
    for name, value in (("jet_speed", jet_speed), ("jet_diameter", jet_diameter), ("pitch_ratio", pitch_ratio)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0.0):
            raise VerifyInputError(f"{name} must be a positive number (got {value!r})")
    if isinstance(phi, bool) or not isinstance(phi, (int, float)) or not (math.isfinite(phi) and 0.0 <= phi <= 1.0):
        raise VerifyInputError(f"phi = u / V_j must lie between 0 (held still) and 1 (runaway) (got {phi!r})")
    if phi == 0.0 and dim == 3:
        raise VerifyInputError("phi = 0 holds the bucket still: in 3D it would wait outside the jet; use phi > 0, or dim = 2 (the section held under the jet)")
    if not (4.0 <= pitch_ratio <= 60.0):
        raise VerifyInputError(f"pitch_ratio D / d_j = {pitch_ratio} is outside 4-60 (built runners: 8-30)")
    if not isinstance(sector, int) or isinstance(sector, bool) or not 1 <= sector <= 7:
        raise VerifyInputError(f"sector must be a whole number of buckets from 1 to 7 (got {sector!r})")
    dp = jet_diameter / 20 if dp is None and dim == 2 else (jet_diameter / 10 if dp is None else dp)
    if not (isinstance(dp, (int, float)) and math.isfinite(dp) and dp > 0.0):
        raise VerifyInputError(f"dp must be a positive length in metres (got {dp!r})")
    if jet_diameter / dp < MIN_ACROSS - 1e-9:
        raise VerifyInputError(f"dp = {dp:g} m is too coarse: the jet ({jet_diameter:g} m) needs {MIN_ACROSS} particles across, dp <= {jet_diameter / MIN_ACROSS:.4g} m")
    return dp, device, walls, dim


def make_bucket(preset, bucket, jet_diameter, stl=None, stl_units="m", stl_jet_axis="-y", stl_radial_axis="+z", stl_origin=None, pitch_diameter=None):
    """The bucket of a case: a preset of :data:`geometry.bucket.PRESETS` scaled to the jet, with
    dimension overrides (``bucket = {"exit_angle": 170, ...}``, fields of ThreeCylinderBucket), or
    the mesh ``stl`` placed in the bucket frame and checked against the jet
    (:func:`pelton_app.cases.bucket_scene.mesh_bucket`: one bucket, ``stl_origin`` in
    ``stl_units``, or a whole runner, its bucket cut out at ``pitch_diameter``).

    Returns
    -------
    geometry.bucket.ThreeCylinderBucket or geometry.bucket_mesh.MeshBucket
    """
    from geometry.bucket import PRESETS
    from geometry.errors import DimensionError

    if stl is not None:
        if preset is not None or bucket:
            raise VerifyInputError("geometry.stl: a mesh replaces the preset: give geometry.stl or geometry.preset (with geometry.bucket), not both")
        return bucket_scene.mesh_bucket(stl, jet_diameter, stl_units, stl_jet_axis, stl_radial_axis, stl_origin, pitch_diameter)
    preset = "double-cup" if preset is None else preset
    if preset not in PRESETS:
        raise VerifyInputError(f"unknown bucket preset {preset!r}: use {' or '.join(PRESETS)}")
    base = PRESETS[preset]() if preset == "klemetsen" else PRESETS[preset](jet_diameter)
    fields = {f.name for f in dataclasses.fields(base)}
    unknown = sorted(set(bucket or {}) - fields)
    if unknown:
        raise VerifyInputError(f"unknown bucket dimension {unknown[0]!r}: use one of {', '.join(sorted(fields))}")
    try:
        return dataclasses.replace(base, **(bucket or {}))
    except (DimensionError, TypeError, ValueError) as exc:
        raise VerifyInputError(f"bucket: {exc}") from None


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, preset=None, bucket=None, stl=None, stl_units="m", stl_jet_axis="-y",
            stl_radial_axis="+z", stl_origin=None, phi=PHI, rpm=None, jet_speed=JET_SPEED, jet_diameter=JET_DIAMETER, pitch_ratio=PITCH_RATIO,
            n_buckets=None, sector=1, profile="uniform", alpha=ALPHA, c0_factor=None, t_end=None, symmetry_plane=False, physics=None, name=NAME):
    """Set up buckets on the pitch circle under a jet.

    Parameters
    ----------
    dp : float, optional
        Particle spacing [m] (default d_j/20 in 2D, d_j/10 in 3D).
    device, walls, dim
        As for every case (2D by default).
    preset : {"double-cup", "klemetsen"}, optional
        Bucket preset ("double-cup" if neither it nor ``stl`` is given); ``bucket`` overrides its
        dimensions (ThreeCylinderBucket fields [m], [deg]).
    stl : str, optional
        A bucket mesh file (STL, PLY, OBJ) in place of the preset: its section in the jet plane
        in 2D, its solid in 3D (:mod:`geometry.bucket_mesh`: placement, checks, walls); or a
        whole runner, whose bucket is cut out by its rotational symmetry with the pitch diameter
        ``pitch_ratio`` d_j.
    stl_units : {"m", "mm"}, optional
        Length unit of the mesh file.
    stl_jet_axis, stl_radial_axis : str, optional
        Axes of the mesh file along which the jet travels and from the runner axis out through
        the bucket ("-y" and "+z": the bucket frame of :mod:`geometry.bucket`).
    stl_origin : sequence of 3 float, optional
        Point of the mesh file, in ``stl_units``, on the pitch circle where the jet axis touches
        it (the file's origin if None).
    phi : float, optional
        Speed ratio u / V_j on the pitch circle [-].
    rpm : float, optional
        Runner speed [1/min]; sets φ = (π rpm / 30) (D / 2) / V_j in place of ``phi``.
    jet_speed, jet_diameter : float, optional
        V_j [m/s] and d_j [m].
    pitch_ratio : float, optional
        D / d_j [-].
    n_buckets : int, optional
        Buckets on the whole runner, z (a whole-runner mesh's own; else Tygun's 15 + D / (2 d_j)
        rounded up if None); sets the bucket period τ = 2π / (z ω) and the sector's spacing.
    sector : int, optional
        3D: buckets simulated, one after the other at the runner's spacing (1: a single bucket).
    profile : {"uniform", "measured"}, optional
        Jet profile.
    alpha, c0_factor : float, optional
        Artificial viscosity [-], speed of sound over V_j [-] (:class:`sph.Physics`'
        ``c0_factor`` if None).
    t_end : float, optional
        Simulated time [s]; None: 2D :data:`RELATIVE_PASSES` transits, 3D until the last bucket
        has left the jet and its water has cleared it.
    symmetry_plane : bool, optional
        3D only: simulate the half x > 0 with the splitter plane x = 0, which holds the jet axis
        and is normal to the runner axis, as a mirror (:mod:`sph.mirror`); torques are the whole
        buckets', the momentum balance reads the particles with their images.
    physics : dict, optional
        Overrides of the scheme's settings.

    Returns
    -------
    Prepared
    """
    if rpm is not None:
        if isinstance(rpm, bool) or not isinstance(rpm, (int, float)) or not (math.isfinite(rpm) and rpm > 0.0):
            raise VerifyInputError(f"rpm must be a positive runner speed in 1/min (got {rpm!r})")
        if isinstance(jet_speed, (int, float)) and jet_speed > 0 and isinstance(pitch_ratio, (int, float)) and isinstance(jet_diameter, (int, float)):
            phi = rpm * math.pi / 30.0 * 0.5 * pitch_ratio * jet_diameter / jet_speed
    dp, device, walls, dim = check_inputs(dp, device, walls, dim, phi, jet_speed, jet_diameter, pitch_ratio, sector)
    c0_factor = tank.check_c0_factor(c0_factor)
    b = make_bucket(preset, bucket, jet_diameter, stl, stl_units, stl_jet_axis, stl_radial_axis, stl_origin, pitch_ratio * jet_diameter)
    preset = None if stl is not None else (preset or "double-cup")
    if dim == 3 and not b.splitter:
        raise VerifyInputError("the 3D rotating case needs a double-cup bucket (preset double-cup, or a mesh whose splitter the jet meets)"
                               + ("" if stl is None else f": the jet meets no splitter ridge of {b.name}"))
    if not isinstance(symmetry_plane, bool):
        raise VerifyInputError(f"symmetry_plane must be true or false (got {symmetry_plane!r})")
    if symmetry_plane and dim != 3:
        raise VerifyInputError("symmetry_plane needs dim = 3 (the 3D buckets' splitter plane x = 0)")
    if symmetry_plane and stl is not None and not b.symmetric:
        from geometry.bucket_mesh import SYMMETRY_TOLERANCE

        raise VerifyInputError(f"symmetry_plane: the mesh {b.name} is not symmetric about its splitter plane x = 0 (a mirrored vertex lies "
                               f"{1e3 * b.asymmetry:.3g} mm from it, more than {1e3 * b.jet_diameter * SYMMETRY_TOLERANCE:.3g} mm): simulate the whole bucket")
    overrides = tank.physics_overrides(physics)
    inlet_profile = jet_profile(profile, jet_speed, jet_diameter)
    R = 0.5 * pitch_ratio * jet_diameter
    runner_z = getattr(b, "n_buckets", None)  # a bucket cut from a whole-runner mesh: the runner's z
    if runner_z is not None and n_buckets is not None and n_buckets != runner_z:
        raise VerifyInputError(f"n_buckets = {n_buckets}, but the runner mesh {b.name} has {runner_z} buckets: leave geometry.n_buckets out")
    z = runner_z if runner_z is not None else (int(math.ceil(15.0 + 0.5 * pitch_ratio)) if n_buckets is None else n_buckets)
    if not isinstance(z, int) or z < 3:
        raise VerifyInputError(f"n_buckets must be a whole number of at least 3 (got {n_buckets!r})")
    u = phi * jet_speed
    omega = u / R
    scheme = tank.physics(walls, jet_speed, c0_factor, alpha, PHYSICS, overrides)
    if dim == 2:
        scene, layout = _translating_section(b, dp, jet_diameter, inlet_profile, R, omega, z, sector, t_end, scheme.h_over_dp)
    else:
        scene, layout = _rotating_buckets(b, dp, jet_diameter, inlet_profile, R, omega, z, sector, t_end, scheme.h_over_dp, symmetry_plane)
    inputs = dict(name=name, dim=dim, dp=dp, walls=walls, preset=preset, stl=None if stl is None else b.name, phi=phi, jet_speed=jet_speed, jet_diameter=jet_diameter,
                  pitch_ratio=pitch_ratio, n_buckets=z, sector=sector if dim == 3 else 1, profile=profile, alpha=alpha,
                  c0_factor=c0_factor, symmetry_plane=symmetry_plane, R=R, omega=omega, u=u)

    previous = {}  # the previous instant's fluid, for the momentum balance over the interval (Prepared.memory)

    def sample(solver):
        f = solver.fields()
        out, gate = _relative_outflow(f, layout, b, dp, dim, jet_diameter)
        now = _compact(f, symmetry_plane)
        balance = _balance_torque(previous.get("fields"), now, layout) if previous else math.nan
        previous["fields"] = now
        return {"t_s": solver.time, "torque_Nm": _recent_torque(solver, layout), "torque_balance_Nm": balance, "outflow_angle_deg": out.angle_deg,
                "outflow_speed_m_s": out.speed, "outflow_speed_3d_m_s": gate["speed_3d"], "outflow_flux_m_s": gate["flux"],
                "outflow_angle_flux_deg": gate["angle_flux"], "outflow_speed_flux_m_s": gate["speed_flux"], "outflow_particles": out.used, "fluid_particles": int(np.count_nonzero(f.fluid))}

    def summarise(solver, series):
        return _summarise(solver, series, inputs, layout, b, inlet_profile, device)

    settings = {k: v for k, v in inputs.items() if k not in ("R", "omega", "u", "name", "stl") and not (k == "preset" and v is None)}
    settings.update(bucket_scene.mesh_settings(stl, stl_units, stl_jet_axis, stl_radial_axis, stl_origin))
    if bucket:
        settings["bucket"] = dict(bucket)  # the preset's dimensions that the run overrode
    settings["t_end"] = layout.t_end
    return Prepared(name, scene, scheme, layout.t_end, OUTPUT_DT, sample, summarise, settings, memory=previous,
                    geometry=SimpleNamespace(bucket=b, layout=layout))


def run(dp=None, device="cpu", walls="adami", dim=None, **options):
    """Run the case (see :func:`prepare`) and compare the efficiency with Euler theory.

    Returns
    -------
    VerifyResult
        ``error``: |η_SPH − η_Euler(β_SPH)| / η_Euler(β_SPH). Extras: ``efficiency``,
        ``torque_nm``, ``power_w``, ``torque_balance_nm``, ``torque_balance_difference``,
        ``outflow_angle_deg`` (relative), ``relative_speed_ratio`` (w₂ / w₁ in the section plane),
        ``relative_speed_ratio_3d`` (the same water's full relative speed over w₁),
        ``relative_speed_ratio_flux`` and ``outflow_angle_flux_deg_mean`` (the full speed and the
        angle of the outflow weighted by each particle's flow through the gate, over the run; see
        :func:`_relative_outflow`), ``euler_efficiency``, ``euler_efficiency_design``, ``phi``, ``omega_rad_s`` and the
        torque history.
    """
    return drive(prepare(dp, device, walls, dim, **options), device)


def jet_profile(profile, jet_speed, jet_diameter):
    """Uniform V_j, or Klemetsen's measured shape (:func:`pelton_app.cases.bucket_static.jet_profile`) on a jet of this diameter."""
    from sph import Profile

    shape = bucket_static.jet_profile(profile, jet_speed)
    return Profile(tuple(np.asarray(shape.r) * jet_diameter / bucket_static.DIAMETER), shape.v)


def _translating_section(b, dp, d, profile, R, omega, z, sector, t_end, h_over_dp):
    """2D: the section moving along −y at u = ω R, the jet above it; torque axis R away."""
    from sph import Motion, Scene

    layers = tank.wall_layers(h_over_dp)
    ps = bucket_scene.section_walls(b, dp, layers)
    u = omega * R
    vmax = float(max(profile.v))
    # at runaway (u = V_j) no water catches the section: the run lasts as long as at phi = 0.9
    t_end = RELATIVE_PASSES * d / max(vmax - u, 0.1 * vmax) + 4.0 * d / vmax if t_end is None else t_end
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end >= 4 * OUTPUT_DT):
        raise VerifyInputError(f"t_end must be a time in seconds of at least {4 * OUTPUT_DT:g} s (got {t_end!r})")
    tip = b.inlet_edge[1]
    plane_y = tip + (FREE_JET + 1.0) * d
    inlet, column, column_vel, column_vol = bucket_scene.jet(2, dp, d, profile, plane_y, tip)
    margin = (layers + 2) * dp
    half = 0.5 * b.width + 1.0 * d
    # the section's own extent too: a one-cup preset (klemetsen) is not centred on the jet
    lo = (min(-half, float(ps.positions[:, 0].min()) - margin), float(ps.positions[:, 1].min()) - u * t_end - margin)
    hi = (max(half, float(ps.positions[:, 0].max()) + margin), plane_y + tank.buffer_layers(h_over_dp) * dp)
    scene = Scene(dim=2, dp=dp, domain_lo=lo, domain_hi=hi)
    scene.add_fluid(column, velocities=column_vel, volumes=column_vol)
    axis_point, axis = (-R, 0.0, 0.0), (0.0, 0.0, -1.0)
    scene.add_body("bucket", ps.positions, ps.normals, ps.volumes, motion=Motion.translation((0.0, -u, 0.0)), torque_axis_point=axis_point, torque_axis=axis)
    scene.add_inlet(inlet, duration=t_end)
    reach = 2.0 * h_over_dp * dp + CV_MARGIN * dp
    box = (ps.positions.min(axis=0) - reach, ps.positions.max(axis=0) + reach)
    box[1][1] = tip + FREE_JET * d
    layout = SimpleNamespace(t_end=float(t_end), axis_point=np.array(axis_point), axis=np.array(axis), bodies=["bucket"], middle=0,
                             window=(0.5 * t_end, t_end), velocity=np.array([0.0, -u, 0.0]), dim=2, box=box)
    return scene, layout


def _rotating_buckets(b, dp, d, profile, R, omega, z, sector, t_end, h_over_dp, half=False):
    """3D: ``sector`` buckets on the pitch circle about the x axis through (0, 0, −R), the jet on
    x = z = 0 (``half``: the side x > 0, the splitter plane a mirror; the wall lattice, at
    (k + 1/2) dp, has no particle on it)."""
    from sph import Motion, Scene

    layers = tank.wall_layers(h_over_dp)
    ps = bucket_scene.body_walls(b, dp, layers)
    if half:
        keep = ps.positions[:, 0] > 0.0
        ps = SimpleNamespace(positions=ps.positions[keep], normals=ps.normals[keep], volumes=ps.volumes[keep])
    centre = np.array([0.0, 0.0, -R])
    pitch = 2.0 * math.pi / z
    # the bucket starts where it is just clear of the jet, upstream (scanned in steps of 0.25 deg)
    r = np.hypot(ps.positions[:, 1] - centre[1], ps.positions[:, 2] - centre[2])
    clear = 0.5 * d + CLEARANCE * dp
    near_axis = ps.positions[np.abs(ps.positions[:, 0]) < clear]
    start = 0.0
    while start > -0.5 * math.pi:
        rotated = _rotate_x(near_axis, centre, start)
        if not np.any(np.abs(rotated[:, 2]) < clear):
            break
        start -= math.radians(0.25)
    reach = -start
    angles = start - pitch * np.arange(sector)
    vmax = float(max(profile.v))
    if t_end is None:
        t_end = (2.0 * reach + pitch * (sector - 1)) / omega + 2.0 * d / vmax
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end >= 4 * OUTPUT_DT):
        raise VerifyInputError(f"t_end must be a time in seconds of at least {4 * OUTPUT_DT:g} s (got {t_end!r})")
    # jet: the inlet above the highest point any bucket reaches while the jet can hit it; the
    # column pre-filled down through the runner, so that the first bucket cuts an established jet
    top = R * math.sin(reach) + float(np.abs(ps.positions[:, 1]).max()) + 1.0 * d
    swept = np.concatenate([_rotate_x(ps.positions, centre, a) for a in np.linspace(angles.min(), angles.max() + omega * t_end, 64)])
    margin = (layers + 4) * dp + d
    jet_box = np.array([0.5 * d, 0.0, 0.5 * d])
    lo = np.minimum(swept.min(axis=0), -jet_box) - margin
    hi = np.maximum(swept.max(axis=0), jet_box) + margin
    hi[1] = max(hi[1], top + tank.buffer_layers(h_over_dp) * dp)
    if half:
        lo[0] = 0.0
    inlet, column, column_vel, column_vol = bucket_scene.jet(3, dp, d, profile, top, lo[1] + 2.0 * dp, mirror=(0, 0.0) if half else None)
    scene = Scene(dim=3, dp=dp, domain_lo=tuple(lo), domain_hi=tuple(hi), symmetry_axis=0 if half else None)
    scene.add_fluid(column, velocities=column_vel, volumes=column_vol)
    names = []
    for k, a in enumerate(angles):
        names.append(f"bucket{k + 1}")
        scene.add_body(names[-1], _rotate_x(ps.positions, centre, a), _rotate_x(ps.normals, np.zeros(3), a), ps.volumes,
                       motion=Motion.rotation(omega, centre=tuple(centre), axis=(1.0, 0.0, 0.0)))
    scene.add_inlet(inlet, duration=t_end)
    layout = SimpleNamespace(t_end=float(t_end), axis_point=centre, axis=np.array([1.0, 0.0, 0.0]), bodies=names, middle=(sector - 1) // 2,
                             window=(0.0, t_end), angles=angles, omega=omega, R=R, dim=3, reach=reach,
                             cv_radius=float(r.max()) + (2.0 * h_over_dp + CV_MARGIN) * dp,
                             cv_half_width=float(np.abs(ps.positions[:, 0]).max()) + (2.0 * h_over_dp + CV_MARGIN) * dp)
    return scene, layout


def _rotate_x(points, centre, angle):
    """Points rotated by ``angle`` [rad] about the x axis through ``centre``."""
    c, s = math.cos(angle), math.sin(angle)
    p = np.asarray(points, dtype=float) - centre
    out = p.copy()
    out[:, 1] = c * p[:, 1] - s * p[:, 2]
    out[:, 2] = s * p[:, 1] + c * p[:, 2]
    return out + centre


def _recent_torque(solver, layout):
    """Mean torque on all buckets over the last write interval [N m] (per metre in 2D)."""
    loads = solver.body_loads()
    recent = loads.time > solver.time - OUTPUT_DT
    total = sum(loads.axial_torque(name)[recent] for name in layout.bodies)
    return float((total * loads.dt[recent]).sum() / max(loads.dt[recent].sum(), 1e-300))


def _compact(f, mirrored=False):
    """The fluid's ids, positions, velocities, masses and the time at one instant (columns 0, 1-3, 4-6, 7, 8);
    ``mirrored``: with the images in the plane x = 0 (ids -1 - id)."""
    fluid = f.fluid
    a = np.concatenate([f.pid[fluid, None].astype(float), f.position[fluid], f.velocity[fluid], f.mass[fluid, None], np.full((int(fluid.sum()), 1), f.time)], axis=1)
    if not mirrored:
        return a
    image = a.copy()
    image[:, 0] = -1.0 - image[:, 0]
    image[:, [1, 4]] *= -1.0
    return np.vstack([a, image])


def _bucket_frame(x, v, layout, t, k):
    """Positions and velocities relative to bucket k, in its own frame (3D), or relative to the moving section (2D)."""
    if layout.dim == 2:
        return x - layout.velocity * t, v - layout.velocity
    angle = layout.angles[k] + layout.omega * t
    w = np.cross(layout.omega * layout.axis, x - layout.axis_point)
    return _rotate_x(x, layout.axis_point, -angle), _rotate_x(v - w, np.zeros(3), -angle)


def _relative_outflow(f, layout, b, dp, dim, d):
    """Relative outflow of the (middle) bucket: gates past both lips, in the bucket's frame.

    Returns the :class:`analysis.outflow.Outflow` of the gates' particles (means over the
    particles) and a dict of the main flow's ``speed_3d`` (the mean full speed, with the
    component along the bucket's length that the section plane leaves out) [m/s], ``flux``
    (the sum of the particles' speeds through the gate, q = w . e with e the gate's normal)
    [m/s], and ``angle_flux`` [deg] and ``speed_flux`` [m/s], the angle and full speed weighted
    by q. A particle's count in a gate of length L is its flow through it times L / q, so the
    particles' mean weights slow water by its longer stay: the cup's late drainage, slow and
    long in the gate, outweighs the passage's outflow; weighted by q each particle counts as the
    flow it carries, the mean of the outflow's energy balance.
    """
    from analysis.outflow import main_flow, outflow_angle

    x, v = _bucket_frame(f.position[f.fluid], f.velocity[f.fluid], layout, f.time, layout.middle)
    lip = b.lip
    beta = math.radians(b.exit_angle)
    picked, through = [], []
    for side in (1.0, -1.0) if b.splitter else (1.0,):
        exit_dir = np.array([side * math.sin(beta), -math.cos(beta)])
        lip_s = np.array([side * lip[0], lip[1]])
        rel = x[:, :2] - lip_s
        along = rel @ exit_dir
        across = rel @ np.array([-exit_dir[1], exit_dir[0]])
        gate = (along >= 0.0) & (along <= 0.4 * d) & (np.abs(across) <= 1.5 * d) & (v[:, :2] @ exit_dir > 0.0)
        if dim == 3:
            gate &= np.abs(x[:, 2]) <= 0.5 * b.length
        mirrored = v[gate].copy()
        mirrored[:, 0] *= side
        picked.append(mirrored)
        through.append(v[gate, :2] @ exit_dir)
    v_gate, q = np.concatenate(picked), np.concatenate(through)
    jet_direction, plane_normal = np.array([0.0, -1.0, 0.0])[:dim], None if dim == 2 else (0.0, 0.0, 1.0)
    keep, deflection = main_flow(v_gate, jet_direction, plane_normal) if len(v_gate) else (np.zeros(0, bool), None)
    gate = {"speed_3d": math.nan, "flux": 0.0, "angle_flux": math.nan, "speed_flux": math.nan}
    if keep.any():
        speed = np.linalg.norm(v_gate[keep], axis=1)
        gate.update(speed_3d=float(speed.mean()), flux=float(q[keep].sum()),
                    angle_flux=float(np.average(deflection[keep], weights=q[keep])),
                    speed_flux=float(np.average(speed, weights=q[keep])))
    return outflow_angle(v_gate, jet_direction, plane_normal), gate


def _balance_torque(before, after, layout):
    """Momentum-balance torque of the water on the bucket(s) between two write instants [N m]."""
    from analysis.torque import momentum_balance_torque
    from sph import FLUID

    views = [SimpleNamespace(pid=a[:, 0].astype(np.int64), time=a[0, 8] if len(a) else 0.0, position=a[:, 1:4], velocity=a[:, 4:7], mass=a[:, 7],
                             kind=np.full(len(a), FLUID)) for a in (before, after)]
    if not (len(before) and len(after)):
        return math.nan
    inside = _control_volume(layout, views[0].time, views[1].time)
    return momentum_balance_torque(views[0], views[1], inside, layout.axis_point, layout.axis)


def _control_volume(layout, t0, t1):
    """The control volume around the bucket(s) between two instants."""
    if layout.dim == 3:
        def inside(x):
            radial = np.hypot(x[:, 1] - layout.axis_point[1], x[:, 2] - layout.axis_point[2])
            return (radial <= layout.cv_radius) & (np.abs(x[:, 0]) <= layout.cv_half_width)
        return inside
    lo, hi = layout.box

    def inside(x):
        shift = layout.velocity[1] * np.array([t1, t0])
        return (x[:, 0] >= lo[0]) & (x[:, 0] <= hi[0]) & (x[:, 1] >= lo[1] + shift[0]) & (x[:, 1] <= hi[1] + shift[1])
    return inside


def _window_mean(t, values, window):
    """Mean of the interval values ending at the instants t within the window (NaNs skipped)."""
    m = (t > window[0] + 1e-12) & (t <= window[1] + 1e-12) & np.isfinite(values)
    return float(values[m].mean()) if m.any() else math.nan


def _summarise(solver, series, inputs, layout, b, profile, device):
    """Torques, power and efficiency against Euler theory."""
    from analysis.torque import passage_period
    from analysis.turbine import hydraulic_efficiency

    t = series.column("t_s")
    loads = solver.body_loads()
    omega, phi, vj, d, dim = inputs["omega"], inputs["phi"], inputs["jet_speed"], inputs["jet_diameter"], inputs["dim"]
    rho = solver.physics.rho0
    r_ = np.linspace(0.0, 0.5 * d, 20001)
    v_ = np.asarray(profile(r_))
    jet_power = 0.5 * rho * (2.0 * np.trapezoid(v_**3, r_) if dim == 2 else 2.0 * math.pi * np.trapezoid(v_**3 * r_, r_))
    flow = 2.0 * np.trapezoid(v_, r_) if dim == 2 else 2.0 * math.pi * np.trapezoid(v_ * r_, r_)
    if dim == 2:
        window = layout.window
        m = (loads.time >= window[0]) & (loads.time <= window[1])
        torque_vane = float((loads.axial_torque("bucket")[m] * loads.dt[m]).sum() / loads.dt[m].sum())
        relative_flow = flow - inputs["u"] * (2.0 * 0.5 * d)
        runner_share = flow / relative_flow if relative_flow > 0.0 else 1.0  # runaway: no water caught
        torque = torque_vane * runner_share
        balance = _window_mean(t, series.column("torque_balance_Nm"), window) * runner_share
        compared = torque
    else:
        tau = passage_period(omega, inputs["n_buckets"])
        middle = layout.bodies[layout.middle]
        torque = float((loads.axial_torque(middle) * loads.dt).sum() / tau)
        window = (0.0, layout.t_end)
        total = sum(loads.axial_torque(name) for name in layout.bodies)
        compared = float((total * loads.dt).sum() / loads.dt.sum())
        balance = _window_mean(t, series.column("torque_balance_Nm"), window)
    power = torque * omega
    efficiency = power / jet_power
    n = series.column("outflow_particles")
    mu = series.column("outflow_angle_deg")
    w2 = series.column("outflow_speed_m_s")
    w2_3d = series.column("outflow_speed_3d_m_s")
    flux = series.column("outflow_flux_m_s")
    mu_flux = series.column("outflow_angle_flux_deg")
    w2_flux = series.column("outflow_speed_flux_m_s")
    ok = (n > 0) & np.isfinite(mu) & (t >= (layout.window[0] if dim == 2 else 0.0))
    beta = float(np.average(mu[ok], weights=n[ok])) if ok.any() else math.nan
    speed2 = float(np.average(w2[ok], weights=n[ok])) if ok.any() else math.nan
    speed2_3d = float(np.average(w2_3d[ok], weights=n[ok])) if ok.any() else math.nan
    flowing = ok & (flux > 0.0) & np.isfinite(w2_flux)
    speed2_flux = float(np.average(w2_flux[flowing], weights=flux[flowing])) if flowing.any() else math.nan
    beta_flux = float(np.average(mu_flux[flowing], weights=flux[flowing])) if flowing.any() else math.nan
    theory = float(hydraulic_efficiency(phi, 1.0, beta)) if math.isfinite(beta) else math.nan
    theory_design = float(hydraulic_efficiency(phi, 1.0, b.exit_angle))
    # the bucket held still (phi = 0): its torque against the momentum theory R M (1 - cos beta)
    static_theory = inputs["R"] * bucket_scene.momentum_flux(profile, d, dim, rho) * (1.0 - math.cos(math.radians(beta))) if phi == 0.0 and math.isfinite(beta) else math.nan
    if phi == 0.0:
        error = abs(torque - static_theory) / static_theory if math.isfinite(static_theory) and static_theory > 0 else math.nan
    else:
        error = abs(efficiency - theory) / theory if math.isfinite(theory) and theory > 0 else math.nan
    difference = (balance - compared) / compared if compared != 0 and math.isfinite(balance) else math.nan
    final = solver.fields()
    relative_speed = speed2 / (vj * (1.0 - phi)) if math.isfinite(speed2) and phi < 1.0 else None
    relative_speed_3d = speed2_3d / (vj * (1.0 - phi)) if math.isfinite(speed2_3d) and phi < 1.0 else None
    relative_speed_flux = speed2_flux / (vj * (1.0 - phi)) if math.isfinite(speed2_flux) and phi < 1.0 else None
    history = {"t_s": t.tolist(), "torque_Nm": [json_number(v) for v in series.column("torque_Nm")]}
    curves = [{"name": "torque", "title": "Torque on the bucket(s)" + (" per metre of span" if dim == 2 else ""), "x_label": "t [s]",
               "y_label": "T [N·m/m]" if dim == 2 else "T [N·m]",
               "series": [{"label": "body torque (write-interval means)", "x": history["t_s"], "y": history["torque_Nm"], "style": "line"}]}]
    return VerifyResult.of_run(
        inputs["name"], METRIC, REFERENCE, error, solver, device, len(final.pid),
        extras={
            "dim": dim, "walls": inputs["walls"], "dp": inputs["dp"], "symmetry_plane": inputs["symmetry_plane"], "dj_over_dp": d / inputs["dp"], "preset": inputs["preset"], "stl": inputs["stl"],
            "phi": phi, "jet_speed_m_s": vj, "jet_diameter_m": d, "pitch_diameter_m": 2.0 * inputs["R"], "n_buckets": inputs["n_buckets"],
            "sector": inputs["sector"], "omega_rad_s": omega, "speed_rpm": omega * 30.0 / math.pi, "profile": inputs["profile"],
            "c0_over_Vj": inputs["c0_factor"], "alpha": inputs["alpha"], "window_s": list(window),
            "torque_nm": torque, "torque_momentum_theory_nm": json_number(static_theory), "power_w": power, "jet_power_w": jet_power, "efficiency": efficiency,
            "torque_body_nm": compared, "torque_balance_nm": json_number(balance), "torque_balance_difference": json_number(difference),
            "outflow_angle_deg": json_number(beta), "relative_speed_ratio": json_number(relative_speed) if relative_speed is not None else None,
            "relative_speed_ratio_3d": json_number(relative_speed_3d) if relative_speed_3d is not None else None,
            "relative_speed_ratio_flux": json_number(relative_speed_flux) if relative_speed_flux is not None else None,
            "outflow_angle_flux_deg_mean": json_number(beta_flux),
            "euler_efficiency": json_number(theory), "euler_efficiency_design": theory_design, "design_exit_angle_deg": b.exit_angle,
            "fluid_particles": int(np.count_nonzero(final.fluid)), "removed": solver.removed, "penetration_worst": solver.penetration_worst,
            "warnings": torque_warnings(relative_speed, d / inputs["dp"], dim, inputs["sector"]),
            "plausibility_warnings": plausibility_warnings(phi, efficiency, theory_design, beta, b.exit_angle),
            "notices": [SECTION_NOTICE] if dim == 2 else [], "torque_history": history, "curves": curves,
        },
    )



EFFICIENCY_TOLERANCE = 0.15
"""Largest acceptable relative deviation of the efficiency from Euler's at 0 < phi < 1 [-]:
Euler keeps the whole relative speed (w2 = w1), and the friction factor k = w2 / w1 of 0.8-0.98
that the textbooks take (Dixon & Hall 2014, ch. 9) lowers 1 - k cos beta by up to 7 % at
beta = 110-120 degrees."""
HELD_TOLERANCE = 0.10
"""Largest acceptable relative deviation of the torque of a bucket held still (phi = 0) from the
momentum theory R M (1 - cos beta) [-], as for the static bucket's force."""
TORQUE_BALANCE = 0.05
"""Largest relative difference of the body and momentum-balance torques [-]
(:mod:`analysis.torque`: two independent estimates of one torque)."""
RUNAWAY_EFFICIENCY = 0.05
"""Largest efficiency at runaway (phi >= 1) and smallest below it [-]: no power is taken from the
jet there, but a turning 3D bucket may brake (its outer half moves faster than the jet and meets
it with its back)."""


def error_limit(result):
    """Tolerance of the case's error at its operating point: :data:`HELD_TOLERANCE` held still,
    :data:`EFFICIENCY_TOLERANCE` at 0 < phi < 1, none at runaway (phi >= 1: no water is caught
    and the error is undefined; the checks judge the run)."""
    phi = float(result["phi"])
    if phi >= 1.0:
        return None
    return HELD_TOLERANCE if phi == 0.0 else EFFICIENCY_TOLERANCE


def checks(result, settings):
    """Checks of a finished ``bucket-rotating`` run, beyond its error (:func:`error_limit`).

    * ``efficiency`` in [-0.05, 4 phi (1 - phi)]: no bucket turns the relative flow further than
      back on itself (beta = 180 degrees, :func:`analysis.turbine.hydraulic_efficiency`), and a
      bucket under a jet takes no power from the runner; at runaway (phi >= 1) at most
      :data:`RUNAWAY_EFFICIENCY`;
    * ``torque balance``: the momentum-balance torque of the control volume within
      :data:`TORQUE_BALANCE` of the body torque (at runaway, where the torque is near zero,
      relative to R rho Q Vj).

    The case's ``warnings`` (:func:`torque_warnings`) flag a film so thin that the water leaves
    at less than :data:`RELATIVE_SPEED_FLOOR` of its relative speed, or a single 3D bucket,
    whose passage catches the water its neighbours would shadow.

    Returns
    -------
    list of pelton_app.cases.acceptance.Check
    """
    phi = float(result["phi"])
    eta = finite_number(result.get("efficiency"))
    if phi < 1.0:
        bound = 4.0 * phi * (1.0 - phi)
        difference = finite_number(result.get("torque_balance_difference"))
        return [
            Check("efficiency", eta, f"in [-0.05, {max(bound, 0.05):.3g}]", eta is not None and -RUNAWAY_EFFICIENCY <= eta <= max(bound, RUNAWAY_EFFICIENCY),
                  "hydraulic efficiency T omega / (rho Q Vj^3 / 2) [-]; at most Euler's 4 phi (1 - phi) of a 180-degree turn"),
            Check("torque balance", difference, f"|.| <= {TORQUE_BALANCE:g}", difference is not None and abs(difference) <= TORQUE_BALANCE,
                  "(momentum-balance torque - body torque) / body torque [-]"),
        ]
    # runaway: the torque is near zero, so the two torques are compared on the jet's scale
    body, balance = finite_number(result.get("torque_body_nm")), finite_number(result.get("torque_balance_nm"))
    scale = float(result["pitch_diameter_m"]) * float(result["jet_power_w"]) / float(result["jet_speed_m_s"]) ** 2  # R rho Q Vj
    gap = None if body is None or balance is None else (balance - body) / scale
    return [
        Check("efficiency", eta, "<= 0.05", eta is not None and eta <= RUNAWAY_EFFICIENCY,
              "hydraulic efficiency [-] at runaway: no power taken from the jet (a turning bucket's outer half overtakes the jet and brakes)"),
        Check("torque balance", gap, f"|.| <= {TORQUE_BALANCE:g}", gap is not None and abs(gap) <= TORQUE_BALANCE,
              "(momentum-balance torque - body torque) / (R M), M = rho Q Vj the jet's momentum flux [-]"),
    ]


ACCEPTANCE = Acceptance(error_limit, checks, stored_warnings)
"""How a finished run is judged (:mod:`pelton_app.stability`)."""
