r"""Case ``bucket-static``: the jet in Klemetsen's static bucket (thesis ch. 6).

The rig of Klemetsen (2010) that Furnes (2013) simulated with DualSPHysics: a jet of
d_j = 37 mm at U0 = 20 m/s into a static bucket of three cylinder shapes
(:func:`geometry.bucket.klemetsen`, reconstructed there), with the pitot-measured jet profile
(thesis appendix B.4, :func:`pelton_app.nozzle.klemetsen_profile`) through a buffer-zone inlet
(:class:`sph.Inlet`) — what the thesis could not do — or a uniform jet for comparison, and
walls of Adami et al. (2012) without repulsive forces, free-slip for the artificial viscosity
(:data:`pelton_app.cases.bucket_scene.WALL_SETTINGS`) and pushing only (``wall_suction = "wall_pressure_floored"`` of :class:`sph.Physics`: a
sheet leaves the lip at zero pressure instead of wrapping round it by suction).

* **3D**: the bucket section extruded over its 0.1 m length with open ends, the round jet on
  its axis in the plane z = 0 of the centreline;
* **3D, half** (``symmetry_plane=True``): the half z > 0 with the jet plane z = 0 as a mirror
  (:mod:`sph.mirror`; Koukouvinis et al. 2009 ran half domains of a Pelton jet): half the
  particles, the whole bucket's force; the centreline lies on the mirror, so the film probe
  reads the particles with their images;
* **2D**: the section itself with a slot jet of width d_j (the "simplified 2D model of a Pelton
  bucket" of the thesis task), for quick runs. With no sideways spreading the 2D film stays as
  thick as the jet, so its wall pressure exceeds the 3D bucket's away from the impact: the 2D
  case checks the machinery and the outflow angle, the 3D case the pressure.

The inlet plane lies :data:`INLET_HEIGHT` d_j above the inlet edge, the jet column is pre-filled
down to the height of the inlet edge, the jet's outer edge :data:`EDGE_CLEARANCE` spacing inside
the inlet edge. Gravity acts along the jet (−y; its effect is of order
g L / U0² = 1/400). Particles leave through the domain's faces beyond the lip, the open ends and
the inlet edge.

Outputs, time-averaged over the second half of the run (the quasi-steady window: the water
reaches the lip at t ≈ 8 ms and the flow is settled from about 15 ms), every quantity also as a
time history:

* **Cp(θ)** along the centreline: the pressure of the bucket's surface-layer particles next
  to the centreline (:mod:`analysis.wall_pressure`), normalised as Cp = p / (ρ U0²) — the
  normalisation of the thesis's post-processing script (appendix B.6 divides the bucket
  pressure by 1e3 · 20²) and of its plate case; the comparison with p / (½ ρ U0²) is reported
  beside it (``error_half_rho_u2``). The ``error`` is the RMS of Cp − Cp_measured at the six tap
  angles, each read as the mean over the particles within ±1.5 dp of arc of the tap;
* the **outflow angle** β: the deflection from the jet direction of the particles crossing an
  exit gate just past the lip (the band 0-:data:`GATE_LENGTH` d_j beyond the lip along the
  lip's tangent), in the section plane, strays excluded (:mod:`analysis.outflow`), against
  the observed 142.4° ± 3° (Klemetsen 2010; Fluent 140°, CFX 142°, DualSPHysics 139°, thesis
  table 6.4.2). The thesis calls it "the position angle the main flow is leaving the bucket";
  its value, and its use in the momentum balance, make it the deflection β of eq. 3.1.4;
* the **film thickness** along the centreline (:mod:`analysis.film`), which the thesis computed
  but could not compare;
* the **force** on the bucket along the jet against the momentum theory M (1 − cos β) with the
  measured β, M = ρ ∫ V² dA the jet's momentum flux (ρ Q V_j for a uniform jet): ``force_ratio``.

References
----------
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, ch. 6, table 6.4.2, appendix B.
L. E. Klemetsen (2010). An experimental and numerical study of the free surface Pelton bucket
flow. MSc thesis, NTNU.
S. Adami, X. Y. Hu, N. A. Adams (2012). A generalized wall boundary condition for smoothed
particle hydrodynamics. J. Comput. Phys. 231, 7057-7075.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from analysis.metrics import STANDARD_GRAVITY
from pelton_app.cases import bucket_scene, tank
from pelton_app.cases.acceptance import Acceptance, Check, finite_number, stored_warnings
from pelton_app.cases.case import Prepared, drive, json_number
from pelton_app.cases.result import VerifyInputError, VerifyResult

NAME = "bucket-static"
DIAMETER = 0.037
"""Jet diameter d_j [m] (thesis table 6.1.1)."""
JET_SPEED = 20.0
"""Nominal jet speed U0 [m/s], the Cp normalisation (thesis table 6.1.1)."""
MEASURED_THETA = (61.5, 91.0, 111.0, 126.0, 144.0, 150.0)
"""Position angles of Klemetsen's pressure taps on the centreline [deg] (thesis appendix B.5)."""
MEASURED_CP = (0.105, 0.142, 0.210, 0.322, 0.419, 0.404)
"""Measured wall pressure at the taps, read as p / (rho U0^2) [-] (thesis appendix B.5)."""
MEASURED_OUTFLOW = (142.4, 3.0)
"""Observed outflow angle and its uncertainty [deg] (thesis table 6.4.2)."""
PEER_OUTFLOW = {"Fluent": 140.0, "CFX": 142.0, "DualSPHysics (Furnes 2013)": 139.0}
"""Outflow angles of other solvers [deg] (thesis table 6.4.2)."""
ALPHA = 0.1
"""Artificial viscosity coefficient [-] (thesis table 6.1.1)."""
T_END = 0.04
"""Simulated time [s]; the second half is the averaging window."""
OUTPUT_DT = 5e-4
"""Write interval [s]."""
INLET_HEIGHT = 3.0
"""Height of the inlet plane above the inlet edge [d_j]: where the jet is free, at zero pressure
(a plane jet's axis pressure is 0.002 p_s three widths upstream of a wall,
:mod:`pelton_app.cases.jet_plate`); an inlet nearer the impact would impose the jet's speed
where it should already have slowed down."""
EDGE_CLEARANCE = 1.0
"""Clearance between the jet's outer edge and the inlet edge [dp]: the reconstruction has the
edge graze the jet (:func:`geometry.bucket.klemetsen`), and the outermost particle column of a
grazing jet, half a spacing from the edge, sheds particles onto its blunt face (the run stops
on wall penetration there at d_j/dp = 20); one spacing of clearance, vanishing with dp, keeps
the jet clear of it."""
GATE_LENGTH = 0.4
"""Length of the exit gate past the lip along the lip's tangent [d_j]."""
FILM_STATIONS = 40
"""Stations of the film thickness along the centreline [-]."""
TAP_HALF_ARC = 1.5
"""Half-width of a tap's reading, as arc length in dp [-]."""
PROFILES = ("measured", "uniform")
"""Jet profiles: Klemetsen's pitot profile (core 20.55 m/s for U0 = 20 m/s) or uniform U0."""
DIMS = (2, 3)
"""Space dimensions; the first is the default."""
DEFAULT_DP = {2: DIAMETER / 20, 3: 0.002}
"""Default particle spacing [m]: d_j/dp = 20 in 2D, dp = 2 mm in 3D."""
DP_SERIES = {2: (DIAMETER / 10, DIAMETER / 20, DIAMETER / 40), 3: (0.002, 0.0015, 0.001)}
"""Spacings of the convergence study [m] (3D: d_j/dp = 18.5, 24.7 and 37)."""
EXTENTS = ()
"""No length must be a whole number of spacings (the curved walls are sampled on the lattice)."""
SHEET_SETTINGS = {"density_out": "exclude"}
"""Fluid leaving the density band is removed and counted, not a stop (:class:`sph.Physics`
``density_out``, DualSPHysics's RhopOut, on by default there): the edge of the thin sheet that
sweeps round the lip's outer corner can stretch single particles below 0.8 ρ0 (p = -0.8 B, a
tension no water film carries) while the rest of the water stays within a few per cent of ρ0;
such particles are dropped rather than the run. The share excluded is reported
(``density_excluded_fraction``) and warned about past 1 %
(:data:`pelton_app.cases.result.EXCLUDED_TOLERANCE`)."""
SHEET_SETTINGS_3D = {**SHEET_SETTINGS, "wall_suction": "pair_floored"}
"""In 3D also fluid-wall pairs that never attract (``wall_suction = "pair_floored"``). With the wall's
pressure floored at 0 alone, the free-surface water at the lip, in tension from its truncated
kernel sum, still pulled itself round the lip's outer corner: the sheet ran down the bucket's
back and the exit gate read β = 65° at dp = 5 mm (59-63° at 4.2 mm) against the lip's 142°;
with the pair floored it leaves along the lip (127° at 5 mm, 130.5° at 3.125 mm). The 2D
section keeps attracting pairs: its film, as thick as the jet, has no thin sheet at the lip,
and with the floor its stability matrix (d_j/dp = 10) read the force 1.11-1.13 times the
momentum theory in five runs, excluded 1.2-4.5 % of the water in five and put a particle
inside the wall at d_j/dp = 20."""
PHYSICS = {dim: {**bucket_scene.WALL_SETTINGS, **sheet, "gravity": (0.0, -STANDARD_GRAVITY, 0.0)}
                  for dim, sheet in ((2, SHEET_SETTINGS), (3, SHEET_SETTINGS_3D))}
"""The case's deviations from :class:`sph.Physics`' defaults, by dimension: the bucket walls
(:data:`pelton_app.cases.bucket_scene.WALL_SETTINGS`), the sheet settings above, and the
engine's gravity along -y in 3D as in 2D (the jet runs down y onto the bucket, as in
Klemetsen's rig)."""
MIN_ACROSS = 6
"""Fewest particles across the jet [-]."""
STAGNATION_MARGIN = 1.2
"""Largest window-mean wall pressure the case vouches for, over the jet's stagnation pressure
½ ρ V_max² [-]: in steady flow Bernoulli bounds the pressure everywhere by the stagnation
pressure of the fastest streamline (gravity adds ρ g Δy ~ 0.003 ρ U0² over the bucket); the
margin holds the weakly compressible window mean's acoustic scatter (with Adami walls the 2D
section, where the water stagnates in the cup, reads 1.01-1.06 of the bound at c0/U0 = 10-20).
DBC wall particles read their repulsion pressure, 16 times the bound on the 2D section."""
COLUMNS = {
    "t_s": "simulated time [s]",
    "force_jet_N": "force of the water on the bucket along the jet, mean over the last write interval [N] (2D: per metre)",
    "outflow_angle_deg": "deflection of the main outflow from the jet direction, in the section plane [deg]",
    "outflow_spread_deg": "standard deviation of that deflection over the main-flow particles in the exit gate [deg]",
    "outflow_speed_m_s": "mean speed of the main-flow particles in the exit gate, in the section plane [m/s]",
    "outflow_particles": "main-flow particles in the exit gate [-]",
    "outflow_strays": "particles in the exit gate excluded as strays [-]",
    "fluid_particles": "fluid particles in the domain [-]",
}
METRIC = "RMS of Cp = p / (rho U0^2) - Cp_measured at Klemetsen's six centreline taps"
REFERENCE = "Klemetsen (2010) pressure taps and outflow 142.4 deg +- 3 (Furnes 2013, NTNU MSc thesis, ch. 6, app. B.5)"
SUMMARY = "jet in Klemetsen's static bucket (2D section, 3D): Cp(theta), outflow angle, film thickness, force"
QUANTITIES = {
    "t_s": ("s", False), "force_jet_N": ("N", True), "outflow_angle_deg": ("deg", False), "outflow_spread_deg": ("deg", False),
    "outflow_particles": ("", False), "outflow_strays": ("", False), "fluid_particles": ("", False), "outflow_speed_m_s": ("m/s", False),
    "outflow_speed_ratio": ("", False), "force_speed_ratio": ("", False),
    "dp": ("m", False), "jet_speed_m_s": ("m/s", False), "outflow_angle_reference_deg": ("deg", False), "outflow_error_deg": ("deg", False),
    "momentum_flux_N": ("N", True), "force_theory_N": ("N", True), "force_design_theory_N": ("N", True), "error": ("", False),
    "error_half_rho_u2": ("", False), "cp_max": ("", False), "cp_stagnation": ("", False), "force_ratio": ("", False), "force_ratio_design": ("", False),
}
"""Units of the columns and result keys (pint text) and which are per metre of span in 2D
(:mod:`pelton_app.presentation`)."""
HEADLINE = (
    ("error", "RMS of Cp - Cp_measured at Klemetsen's six taps", None, ""),
    ("outflow_angle_deg", "outflow angle β", "outflow_angle_reference_deg", "observed, Klemetsen (2010), ± 3°"),
    ("force_jet_N", "force along the jet", "force_theory_N", "momentum theory M (1 - cos β), simulated β"),
    ("force_jet_N", "force along the jet", "force_design_theory_N", "momentum theory M (1 - cos β), design β"),
)
"""The rows the report opens with (:mod:`pelton_app.presentation`)."""
MAIN_CHART = "cp_theta"
ERROR_FORMAT = {"relative": False, "unit": "", "label": "RMS ΔCp, absolute"}
"""The error is an absolute difference of pressure coefficients, not a fraction of them."""
SECTION_NOTICE = ("2D section: a check of the scheme's machinery (walls, inlet, exit gate), not a prediction of the 3D bucket: the section's "
                  "water cannot spread across the bucket, its film stays as thick as the jet, and its wall pressure and outflow angle are not "
                  "the bucket's; compare a 3D run (resolution.dim = 3) with the taps and the observed outflow")
"""The notice of every 2D run's result."""


def jet_profile(profile, jet_speed):
    """The inlet profile: ``"measured"`` (Klemetsen's shape, scaled with U0) or ``"uniform"``."""
    from pelton_app.nozzle import klemetsen_profile
    from sph import Profile

    if profile not in PROFILES:
        raise VerifyInputError(f"jet profile {profile!r} is unknown: use {' or '.join(PROFILES)}")
    if not (isinstance(jet_speed, (int, float)) and math.isfinite(jet_speed) and jet_speed > 0.0):
        raise VerifyInputError(f"jet_speed must be a positive speed in m/s (got {jet_speed!r})")
    if profile == "uniform":
        return Profile.uniform(float(jet_speed))
    measured = klemetsen_profile(0.5 * DIAMETER)
    return measured.scaled(max(measured.v) * jet_speed / JET_SPEED)


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, stl=None, stl_units="m", stl_jet_axis="-y", stl_radial_axis="+z", stl_origin=None,
            profile="measured", jet_speed=JET_SPEED, alpha=ALPHA, c0_factor=None, t_end=T_END, symmetry_plane=False, physics=None):
    """Set up the jet in the static bucket.

    Parameters
    ----------
    dp : float, optional
        Particle spacing [m]; at least :data:`MIN_ACROSS` across the jet. None takes
        :data:`DEFAULT_DP`.
    device : str, optional
        Warp device.
    walls : {"adami", "dbc"}, optional
        Wall condition.
    dim : {2, 3}, optional
        Space dimension (2 if None).
    stl : str, optional
        A bucket mesh (STL, PLY, OBJ) in place of Klemetsen's, under the rig's jet (d_j = 37 mm):
        its section in the jet plane in 2D, its solid in 3D (:mod:`geometry.bucket_mesh`); the
        centreline, the lip and the design exit angle are read from it, the taps are Klemetsen's.
    stl_units, stl_jet_axis, stl_radial_axis, stl_origin : optional
        The mesh's units and placement (:func:`pelton_app.cases.bucket_scene.mesh_bucket`).
    profile : {"measured", "uniform"}, optional
        Jet velocity profile.
    jet_speed : float, optional
        Nominal jet speed U0 [m/s].
    alpha : float, optional
        Artificial viscosity coefficient [-].
    c0_factor : float, optional
        Speed of sound over U0 [-]; :class:`sph.Physics`' ``c0_factor`` if None.
    t_end : float, optional
        Simulated time [s]; the averaging window is its second half.
    symmetry_plane : bool, optional
        3D only: simulate the half z > 0 with the jet plane z = 0 as a mirror (:mod:`sph.mirror`),
        the bucket and the jet being symmetric about it; loads are the whole bucket's, the film
        and the probes read the particles with their images.
    physics : dict, optional
        Overrides of the scheme's settings (:func:`pelton_app.cases.tank.physics_overrides`).

    Returns
    -------
    Prepared
    """
    from geometry.bucket import klemetsen
    from sph import Scene

    dim = tank.check_dim(dim, DIMS)
    device, walls = tank.check_device(device), tank.check_walls(walls)
    dp = DEFAULT_DP[dim] if dp is None else dp
    if not (isinstance(dp, (int, float)) and math.isfinite(dp) and dp > 0.0):
        raise VerifyInputError(f"dp must be a positive length in metres (got {dp!r})")
    if DIAMETER / dp < MIN_ACROSS - 1e-9:
        raise VerifyInputError(f"dp = {dp:g} m is too coarse: the jet ({DIAMETER} m) needs {MIN_ACROSS} particles across, dp <= {DIAMETER / MIN_ACROSS:.4g} m")
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end >= 4 * OUTPUT_DT):
        raise VerifyInputError(f"t_end must be a time in seconds of at least {4 * OUTPUT_DT:g} s (got {t_end!r})")
    c0_factor = tank.check_c0_factor(c0_factor)
    if not isinstance(symmetry_plane, bool):
        raise VerifyInputError(f"symmetry_plane must be true or false (got {symmetry_plane!r})")
    if symmetry_plane and dim != 3:
        raise VerifyInputError("symmetry_plane needs dim = 3: the 2D section has no symmetry plane across it")
    mirror = (2, 0.0) if symmetry_plane else None
    inlet_profile = jet_profile(profile, jet_speed)
    overrides = tank.physics_overrides(physics)

    scheme = tank.physics(walls, float(jet_speed), c0_factor, alpha, PHYSICS[dim], overrides)
    d = DIAMETER
    bucket = klemetsen() if stl is None else bucket_scene.mesh_bucket(stl, d, stl_units, stl_jet_axis, stl_radial_axis, stl_origin)
    layers = tank.wall_layers(scheme.h_over_dp)
    if dim == 2:
        ps = bucket_scene.section_walls(bucket, dp, layers)
        wall_pos, wall_normals, wall_volumes = ps.positions, ps.normals, ps.volumes
    elif stl is None:
        wall_pos, wall_normals, wall_volumes = bucket_scene.extruded_walls(bucket, dp, layers, half=symmetry_plane)
    else:
        wall_pos, wall_normals, wall_volumes = _mesh_walls(bucket, dp, layers, symmetry_plane)
    edge, lip = bucket.inlet_edge, bucket.lip
    plane_y = edge[1] + INLET_HEIGHT * d
    # the jet's edge one clearance inside a single cup's inlet edge; a double cup's splitter takes it on its axis
    axis_x = 0.0 if bucket.splitter else EDGE_CLEARANCE * dp
    inlet, column, column_vel, column_vol = bucket_scene.jet(dim, dp, d, inlet_profile, plane_y, edge[1], axis_x=axis_x, mirror=mirror)

    margin = (layers + 2) * dp
    buffer_top = plane_y + tank.buffer_layers(scheme.h_over_dp) * dp
    lo = [min(-0.5 * d - 1.5 * d, float(wall_pos[:, 0].min()) - margin), float(wall_pos[:, 1].min()) - margin]
    hi = [max(lip[0] + 1.0 * d, float(wall_pos[:, 0].max()) + margin), buffer_top]
    if dim == 3:
        lo.append(0.0 if symmetry_plane else -0.5 * bucket.length - 0.5 * d)
        hi.append(0.5 * bucket.length + 0.5 * d)
    scene = Scene(dim=dim, dp=dp, domain_lo=tuple(lo), domain_hi=tuple(hi), symmetry_axis=None if mirror is None else mirror[0])
    scene.add_fluid(column, velocities=column_vel, volumes=column_vol)
    scene.add_body("bucket", wall_pos, wall_normals, wall_volumes)
    scene.add_inlet(inlet, duration=t_end)
    u0 = float(jet_speed)

    probe = _centreline_probe(bucket, wall_pos, dp, dim)
    h = scheme.h_over_dp * dp
    rho_u2 = scheme.rho0 * u0**2
    exit_dir = np.array([math.sin(math.radians(bucket.exit_angle)), -math.cos(math.radians(bucket.exit_angle))])
    jet_dir = np.array([0.0, -1.0, 0.0])[:dim]

    def sample(solver):
        f = solver.fields()
        body = f.kind == 0
        p = f.pressure[body][probe.wall]
        fluid = f.fluid
        x, v = f.position[fluid, :dim], f.velocity[fluid, :dim]
        along = (x[:, :2] - lip) @ exit_dir
        across = (x[:, :2] - lip) @ np.array([-exit_dir[1], exit_dir[0]])
        in_gate = (along >= 0.0) & (along <= GATE_LENGTH * d) & (np.abs(across) <= 1.5 * d) & (v[:, :2] @ exit_dir > 0.0)
        from analysis.outflow import outflow_angle

        out = outflow_angle(v[in_gate], jet_dir, None if dim == 2 else (0.0, 0.0, 1.0))
        loads = solver.body_loads()
        recent = loads.time > solver.time - OUTPUT_DT
        force = (loads.force[recent, 0] * loads.dt[recent, None]).sum(axis=0) / max(loads.dt[recent].sum(), 1e-300)
        return {
            "t_s": solver.time,
            "force_jet_N": float(force[:dim] @ jet_dir),
            "outflow_angle_deg": out.angle_deg,
            "outflow_spread_deg": out.spread_deg,
            "outflow_speed_m_s": out.speed,
            "outflow_particles": out.used,
            "outflow_strays": out.excluded,
            "fluid_particles": int(np.count_nonzero(fluid)),
            "cp_wall": p / rho_u2,
            "film_m": _film(f, probe, h, dim, symmetry_plane),
        }

    def summarise(solver, series):
        return _summarise(solver, series, dict(dim=dim, walls=walls, dp=dp, profile=profile, jet_speed=u0, alpha=alpha, c0_factor=c0_factor, t_end=t_end,
                                               symmetry_plane=symmetry_plane, design_beta=bucket.exit_angle, stl=None if stl is None else bucket.name),
                          probe, inlet_profile, device)

    settings = {"dp": dp, "dim": dim, "walls": walls, "profile": profile, "jet_speed": u0, "alpha": alpha, "c0_factor": c0_factor, "t_end": t_end, "symmetry_plane": symmetry_plane,
                **bucket_scene.mesh_settings(stl, stl_units, stl_jet_axis, stl_radial_axis, stl_origin)}
    return Prepared(NAME, scene, scheme, float(t_end), OUTPUT_DT, sample, summarise, settings)


def _mesh_walls(bucket, dp, layers, half):
    """3D walls of a mesh bucket (:func:`pelton_app.cases.bucket_scene.body_walls`); ``half``: the
    side z > 0 of a mesh checked symmetric about the jet plane z = 0."""
    from geometry.bucket_mesh import SYMMETRY_TOLERANCE, mirror_distance

    ps = bucket_scene.body_walls(bucket, dp, layers)
    if not half:
        return ps.positions, ps.normals, ps.volumes
    off = mirror_distance(bucket.solid, 2)
    if off > SYMMETRY_TOLERANCE * bucket.jet_diameter:
        raise VerifyInputError(f"symmetry_plane: the mesh {bucket.name} is not symmetric about the jet plane z = 0 (a mirrored vertex lies "
                               f"{1e3 * off:.3g} mm from it, more than {1e3 * SYMMETRY_TOLERANCE * bucket.jet_diameter:.3g} mm): simulate the whole bucket")
    keep = ps.positions[:, 2] > 0.0
    return ps.positions[keep], ps.normals[keep], ps.volumes[keep]


def run(dp=None, device="cpu", walls="adami", dim=None, **options):
    """Run the static bucket and compare with Klemetsen's measurements (see :func:`prepare`).

    Returns
    -------
    VerifyResult
        ``error``: RMS of Cp - Cp_measured at the taps [-]. Extras: ``outflow_angle_deg``,
        ``outflow_spread_deg``, ``outflow_error_deg`` (against 142.4 deg), ``force_ratio``
        (mean force along the jet over M (1 - cos beta) with the measured beta),
        ``force_ratio_design`` (with the bucket's exit angle), ``error_half_rho_u2``, ``cp_taps``,
        the Cp(theta) and film-thickness curves, the window, resolution and particle counts.
    """
    return drive(prepare(dp, device, walls, dim, **options), device)


def _centreline_probe(bucket, wall_pos, dp, dim):
    """The surface-layer wall particles next to the centreline with their θ, and the film stations."""
    from analysis.wall_pressure import particles_along_curve

    c = bucket.centreline()
    near_plane = np.ones(len(wall_pos), dtype=bool) if dim == 2 else np.abs(wall_pos[:, 2]) < dp
    idx = np.flatnonzero(near_plane)
    near = particles_along_curve(wall_pos[idx, :2], c.points[:, :2], c.theta, dp)
    wall = idx[near.index]
    order = np.argsort(near.parameter)
    stations = np.linspace(0, len(c.points) - 1, FILM_STATIONS).round().astype(int)
    radius = np.interp(near.parameter[order], c.theta[::-1], c.radius[::-1])
    return SimpleNamespace(
        wall=wall[order], theta=near.parameter[order], arc_deg=np.degrees(TAP_HALF_ARC * dp / radius),
        stations=c.points[stations, :dim], normals=c.normals[stations, :dim], station_theta=c.theta[stations],
    )


def _film(f, probe, h, dim, symmetry_plane=False):
    """Film thickness at the centreline stations [m], from the particles near the plane z = 0
    (with a symmetry plane there, the particles and their mirror images)."""
    from analysis.film import film_thickness
    from sph import FLUID

    if dim == 3:
        near = np.abs(f.position[:, 2]) < 2.5 * h
        position, density, mass, kind = f.position[near], f.density[near], f.mass[near], f.kind[near]
        if symmetry_plane:
            position = np.vstack([position, position * np.array([1.0, 1.0, -1.0])])
            density, mass, kind = (np.concatenate([a, a]) for a in (density, mass, kind))
        f = SimpleNamespace(dim=3, position=position, density=density, mass=mass, kind=kind)
    return film_thickness(f, probe.stations, probe.normals, h, kinds=(FLUID, 0), max_thickness=1.5 * DIAMETER)


def stagnation_cp(core_speed, jet_speed):
    """The jet's stagnation pressure ½ ρ V_max² over ρ U0², the bound of a steady flow's pressure [-].

    >>> round(stagnation_cp(20.55, 20.0), 4)
    0.5279
    """
    return 0.5 * (core_speed / jet_speed) ** 2


def stagnation_warnings(cp_max, core_speed, jet_speed):
    """Why the wall pressure of a finished run cannot be trusted, in words (empty if it can).

    Parameters
    ----------
    cp_max : float
        Largest window-mean wall pressure along the centreline, over ρ U0² [-].
    core_speed, jet_speed : float
        The jet's fastest speed V_max and its nominal speed U0 [m/s].

    Examples
    --------
    >>> stagnation_warnings(0.45, 20.55, 20.0)
    []
    >>> stagnation_warnings(2.6, 20.55, 20.0)[0].split(":")[0]
    "wall pressure not the water's"
    """
    bound = stagnation_cp(core_speed, jet_speed)
    if not math.isfinite(cp_max) or cp_max <= STAGNATION_MARGIN * bound:
        return []
    return [f"wall pressure not the water's: the centreline reads Cp = {cp_max:.3g}, {cp_max / bound:.2g} times the jet's stagnation pressure "
            f"{bound:.3g} that bounds a steady flow (DBC's repulsion, or acoustic noise the scheme does not damp)"]


def plausibility_warnings(dim, error, beta, force_ratio_design, design_beta):
    """How far a finished run is from the measurements and the design theory, in words (empty
    when it is near them).

    Unlike ``warnings`` (why the result is not the scheme's answer) these say that the answer is
    not what the bucket does; they do not classify a run (:mod:`pelton_app.stability`).

    Parameters
    ----------
    dim : int
        Space dimension.
    error : float
        RMS of Cp - Cp_measured at the taps [-].
    beta : float
        Window-mean outflow angle [deg].
    force_ratio_design : float
        Force along the jet over the momentum theory M (1 - cos β) with the design β [-].
    design_beta : float
        The bucket's design exit angle [deg].

    Examples
    --------
    >>> plausibility_warnings(3, 0.05, 140.0, 1.02, 164.0)
    []
    >>> [w.split(":")[0] for w in plausibility_warnings(2, 0.154, 89.0, 0.62, 164.0)]
    ['outflow angle far from the observed', 'force far from the design theory', 'wall pressure far from the taps']
    """
    said = []
    if math.isfinite(beta) and abs(beta - MEASURED_OUTFLOW[0]) > OUTFLOW_TOLERANCE:
        said.append(f"outflow angle far from the observed: β = {beta:.1f}° is {beta - MEASURED_OUTFLOW[0]:+.1f}° from the observed "
                    f"{MEASURED_OUTFLOW[0]:g} ± {MEASURED_OUTFLOW[1]:g}° (Klemetsen 2010), more than {OUTFLOW_TOLERANCE:g}°")
    if math.isfinite(force_ratio_design) and abs(force_ratio_design - 1.0) > FORCE_TOLERANCE:
        said.append(f"force far from the design theory: the force along the jet is {force_ratio_design:.3g} times the momentum theory "
                    f"M (1 - cos β) with the bucket's design β = {design_beta:g}°")
    if error is not None and math.isfinite(error) and error > CP_RMS_TOLERANCE:
        said.append(f"wall pressure far from the taps: Cp deviates from Klemetsen's six taps by {error:.3g} RMS, more than {CP_RMS_TOLERANCE:g} "
                    f"(a third of the taps' rise)" + (" (a 2D section's pressure is not the bucket's)" if dim == 2 else ""))
    return said


def _summarise(solver, series, inputs, probe, inlet_profile, device):
    """Window means, the comparison with the measurements and the curves of the report."""
    from analysis.wall_pressure import mean_at

    dim, dp, u0 = inputs["dim"], inputs["dp"], inputs["jet_speed"]
    t = series.column("t_s")
    window = t >= 0.5 * inputs["t_end"] - 1e-12
    cp = series.stack("cp_wall")[window].mean(axis=0)
    half_width = [probe.arc_deg[np.argmin(np.abs(probe.theta - th))] for th in MEASURED_THETA]
    cp_taps = np.array([mean_at(probe.theta, cp, [th], w)[0] for th, w in zip(MEASURED_THETA, half_width)])
    measured = np.asarray(MEASURED_CP)
    error = float(np.sqrt(np.nanmean((cp_taps - measured) ** 2))) if np.isfinite(cp_taps).any() else math.nan
    error_half = float(np.sqrt(np.nanmean((2.0 * cp_taps - measured) ** 2))) if np.isfinite(cp_taps).any() else math.nan

    n = series.column("outflow_particles")[window]
    mu = series.column("outflow_angle_deg")[window]
    sd = series.column("outflow_spread_deg")[window]
    ok = (n > 0) & np.isfinite(mu)
    if ok.any():
        beta = float(np.average(mu[ok], weights=n[ok]))
        spread = float(math.sqrt(np.average(sd[ok] ** 2 + (mu[ok] - beta) ** 2, weights=n[ok])))
    else:
        beta = spread = math.nan
    momentum = bucket_scene.momentum_flux(inlet_profile, DIAMETER, dim, solver.physics.rho0)
    jet_dir = np.array([0.0, -1.0, 0.0])[:dim]
    force = float(solver.body_loads().mean_force("bucket", 0.5 * inputs["t_end"], np.inf)[:dim] @ jet_dir)
    theory = momentum * (1.0 - math.cos(math.radians(beta))) if math.isfinite(beta) else math.nan
    w2 = series.column("outflow_speed_m_s")[window]
    speed = float(np.average(w2[ok], weights=n[ok])) if ok.any() else math.nan
    # the outflow speed over the jet's that the force implies, F = M (1 - k cos beta), with beta
    # as measured in the gate: below the gate's own ratio where water leaves the cup elsewhere
    implied = (force / momentum - 1.0) / -math.cos(math.radians(beta)) if math.isfinite(beta) and abs(math.cos(math.radians(beta))) > 1e-3 else math.nan
    design_beta = inputs["design_beta"]
    film = series.stack("film_m")[window].mean(axis=0)
    bins = np.arange(40.0, 206.0, 4.0)
    centres = 0.5 * (bins[1:] + bins[:-1])
    which = np.digitize(probe.theta, bins) - 1
    cp_binned = [json_number(cp[which == k].mean()) if np.any(which == k) else None for k in range(len(centres))]
    cp_max = max((v for v in cp_binned if v is not None), default=math.nan)
    core_speed = float(np.max(inlet_profile.v))
    final = solver.fields()
    curves = [
        {"name": "cp_theta", "title": "Centreline wall pressure", "x_label": "position angle θ [deg]", "y_label": "Cp = p / (ρ U0²) [-]",
         "series": [{"label": "SPH, window mean", "x": centres.tolist(), "y": cp_binned, "style": "line"},
                    {"label": "Klemetsen (2010), taps", "x": list(MEASURED_THETA), "y": list(MEASURED_CP), "style": "points"},
                    {"label": "taps read as p / (½ ρ U0²)", "x": list(MEASURED_THETA), "y": [v / 2.0 for v in MEASURED_CP], "style": "points"}]},
        {"name": "film", "title": "Water-film thickness on the centreline", "x_label": "position angle θ [deg]", "y_label": "film thickness / d_j [-]",
         "series": [{"label": "SPH, window mean", "x": probe.station_theta.tolist(), "y": [json_number(v / DIAMETER) for v in film], "style": "line"}]},
        {"name": "outflow", "title": "Outflow angle", "x_label": "t [s]", "y_label": "β [deg]",
         "series": [{"label": "SPH", "x": t.tolist(), "y": [json_number(v) for v in series.column("outflow_angle_deg")], "style": "line"},
                    {"label": "observed 142.4°", "x": [float(t[0]), float(t[-1])], "y": [MEASURED_OUTFLOW[0]] * 2, "style": "line"}]},
    ]
    return VerifyResult.of_run(
        NAME, METRIC, REFERENCE, error, solver, device, len(final.pid),
        extras={
            "dim": dim,
            "stl": inputs["stl"],
            "walls": inputs["walls"],
            "dp": dp,
            "dj_over_dp": DIAMETER / dp,
            "symmetry_plane": inputs["symmetry_plane"],
            "profile": inputs["profile"],
            "jet_speed_m_s": u0,
            "c0_over_U0": inputs["c0_factor"],
            "alpha": inputs["alpha"],
            "window_s": [0.5 * inputs["t_end"], inputs["t_end"]],
            "cp_normalisation": "p / (rho U0^2)",
            "cp_taps": [json_number(v) for v in cp_taps],
            "cp_measured": list(MEASURED_CP),
            "theta_taps_deg": list(MEASURED_THETA),
            "error_half_rho_u2": error_half,
            "outflow_angle_deg": json_number(beta),
            "outflow_spread_deg": json_number(spread),
            "outflow_angle_reference_deg": MEASURED_OUTFLOW[0],
            "outflow_error_deg": json_number(beta - MEASURED_OUTFLOW[0]),
            "force_jet_N": force,
            "momentum_flux_N": momentum,
            "force_theory_N": json_number(theory),
            "force_design_theory_N": momentum * (1.0 - math.cos(math.radians(design_beta))),
            "force_ratio": json_number(force / theory) if math.isfinite(theory) else None,
            "force_ratio_design": force / (momentum * (1.0 - math.cos(math.radians(design_beta)))),
            "outflow_speed_ratio": json_number(speed / core_speed),
            "force_speed_ratio": json_number(implied),
            "film_theta_deg": probe.station_theta.tolist(),
            "film_thickness_m": [json_number(v) for v in film],
            "fluid_particles": int(np.count_nonzero(final.fluid)),
            "removed": solver.removed,
            "penetration_worst": solver.penetration_worst,
            "cp_max": json_number(cp_max),
            "cp_stagnation": stagnation_cp(core_speed, u0),
            "warnings": stagnation_warnings(cp_max, core_speed, u0),
            "plausibility_warnings": plausibility_warnings(dim, error, beta, force / (momentum * (1.0 - math.cos(math.radians(design_beta)))), design_beta),
            "notices": [SECTION_NOTICE] if dim == 2 else [],
            "curves": curves,
        },
    )



CP_RMS_TOLERANCE = 0.10
"""Largest acceptable RMS deviation of the 3D run's Cp from Klemetsen's six taps [-]: the taps
rise from 0.105 to 0.419 over the bucket (:data:`MEASURED_CP`, mean 0.27); an error above 0.1, a
third of that rise, no longer tells the pressure's trend. The 2D section is not the measured
bucket (its film stays as thick as the jet): there the checks judge the run."""
FORCE_TOLERANCE = 0.10
"""Largest relative deviation of the window-mean force along the jet from the momentum theory
M (1 - cos beta) with the measured outflow beta [-]."""
OUTFLOW_TOLERANCE = 10.0
"""Largest deviation of the 3D run's outflow angle from the observed 142.4 degrees [deg]: three
times the observation's +-3 (:data:`MEASURED_OUTFLOW`); Fluent, CFX and DualSPHysics lie within
3.4 of it (:data:`PEER_OUTFLOW`)."""


def error_limit(result):
    """Tolerance of the case's error: :data:`CP_RMS_TOLERANCE` in 3D, none in 2D (the section is
    not the measured bucket)."""
    return CP_RMS_TOLERANCE if int(result["dim"]) == 3 else None


def outflow_check(beta, dim):
    """The outflow angle: in 3D within :data:`OUTFLOW_TOLERANCE` of the observed 142.4 degrees,
    in 2D (the section is not the measured bucket) a main outflow turned by 0-180 degrees."""
    if dim == 3:
        deviation = None if beta is None else beta - MEASURED_OUTFLOW[0]
        return Check("outflow", deviation, f"|.| <= {OUTFLOW_TOLERANCE:g} deg", deviation is not None and abs(deviation) <= OUTFLOW_TOLERANCE,
                     "outflow angle - the observed 142.4 deg [deg]")
    return Check("outflow", beta, "in (0, 180]", beta is not None and 0.0 < beta <= 180.0, "deflection of the main outflow from the jet [deg]")


def checks(result, settings):
    """Checks of a finished ``bucket-static`` run, beyond its error (:func:`error_limit`).

    * ``force``: the window-mean force along the jet within :data:`FORCE_TOLERANCE` of the
      momentum theory M (1 - cos beta) with the measured outflow beta;
    * ``outflow``: :func:`outflow_check`;
    * ``pressure``: the largest window-mean centreline wall pressure at most
      :data:`STAGNATION_MARGIN` times the jet's stagnation pressure, the bound of a steady flow
      (Bernoulli); the case warns beyond it (:func:`stagnation_warnings`: DBC's repulsion).

    Returns
    -------
    list of pelton_app.cases.acceptance.Check
    """
    force, beta = finite_number(result.get("force_ratio")), finite_number(result.get("outflow_angle_deg"))
    cp_max, bound = finite_number(result.get("cp_max")), float(result["cp_stagnation"])
    return [
        Check("force", force, "within 10 % of 1", force is not None and abs(force - 1.0) <= FORCE_TOLERANCE, "window-mean force along the jet / M (1 - cos beta) [-]"),
        outflow_check(beta, int(result["dim"])),
        Check("pressure", None if cp_max is None else cp_max / bound, f"<= {STAGNATION_MARGIN:g}", cp_max is not None and cp_max <= STAGNATION_MARGIN * bound,
              "largest window-mean centreline wall pressure / the jet's stagnation pressure [-]"),
    ]


ACCEPTANCE = Acceptance(error_limit, checks, stored_warnings)
"""How a finished run is judged (:mod:`pelton_app.stability`)."""
