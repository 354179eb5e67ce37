r"""Case ``vane``: a jet turned by a fixed curved vane, the film benchmark (2D, 3D).

A jet of speed V and thickness b (2D slot) or diameter d (3D round jet) runs tangentially onto
a curved vane (:class:`geometry.vane.CurvedVane`): a straight lead-in under the jet, a circular
arc of radius :data:`RADIUS_RATIO` d that turns it by β_v (:data:`TURNING`, 165° like a Pelton
bucket's outflow, or 90°), a straight lead-out. No gravity, so the inviscid answer is exact:
the sheet keeps its speed, w₂/w₁ = 1, leaves along the wall's exit tangent, β = β_v, and pushes
the vane with F = ρ Q (V − w₂ cos β, −w₂ sin β) (:func:`analysis.vane.momentum_force`). What the
scheme takes from the sheet's speed on the way is what a Pelton bucket's film loses to
numerical dissipation, without the bucket's three-dimensional cup around it. In 3D the vane is
open at its sides (:data:`FREE_WIDTH_3D` d wide), and the sheet that the arc's pressure spreads
across it runs partly off them before the gate; with ``sides`` it is a trough, side walls
:data:`SIDE_HEIGHT` d high at z = ±W/2 with W a bucket's width (:data:`WIDTH_3D`), which turns
the whole jet as a bucket's cup does and spreads it into a bucket's film.

Outputs (window :data:`WINDOW` in units of the transit time T = path / V, the jet having reached
the exit gate and settled):

* the **speed ratio** w₂/w₁: the mean speed of the main flow in an exit gate (a slab from
  :data:`GATE` [0] to [1] jet sizes past the lead-out's end, normal to the exit direction) over
  the jet speed, strays left out (:func:`analysis.vane.turned_jet`); the **error** is 1 − w₂/w₁;
* the **outflow angle** β against β_v; the **energy ratio**, the kinetic energy the outflow
  keeps; the share of the jet's flow that passes the gate (on a 3D vane without sides water
  leaves over them);
* the **force** on the vane over the window against ρ Q V (1 − cos β) with the measured β
  (``force_ratio``) and against the momentum balance with the measured β and w₂
  (``force_balance_ratio``, the consistency of force and outflow);
* the **speed ratio real water would keep**, the flat-plate boundary-layer estimate over the
  wetted length (:func:`analysis.vane.boundary_layer_speed_ratio`, water at 20 °C).

Scheme: :class:`sph.Physics`' defaults (:func:`pelton_app.cases.tank.physics`) with
c0 = ``c0_factor`` V, the bucket cases' wall settings (the walls push and never pull, free-slip
for the viscosity: :data:`pelton_app.cases.bucket_scene.WALL_SETTINGS`), no gravity, and the
low-dissipation scheme chosen on this case (:data:`PHYSICS`): smooth walls and the Riemann
fluxes with no artificial viscosity (``alpha`` = 0) and no delta-SPH. ``alpha`` and ``physics``
put any other scheme on the same vane (e.g. ``alpha = 0.1``, ``physics = {"riemann": False,
"density_diffusion": True, "smooth_walls": False}``, the bucket cases' scheme).

References
----------
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, §3.1 (the momentum balance).
H. Schlichting, K. Gersten (2017). Boundary-Layer Theory, 9th ed. Springer (skin friction).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from geometry.bucket import WIDTH_OVER_JET
from pelton_app.cases import bucket_scene, tank
from pelton_app.cases.acceptance import Acceptance, Check, finite_number
from pelton_app.cases.case import Prepared, check_number, drive, json_number
from pelton_app.cases.result import VerifyInputError, VerifyResult

NAME = "vane"
JET_SPEED = 20.0
"""Jet speed V [m/s] (the bucket cases' model jet)."""
JET_SIZE = 0.02
"""Slot width b (2D) or jet diameter d (3D) [m]."""
RADIUS_RATIO = 2.5
"""Radius of the vane's arc over the jet size [-]: a bucket's cup radius is of the jet's size."""
TURNING = 165.0
"""Turning angle β_v [deg] (a Pelton bucket turns the relative flow by about 165°)."""
TURNINGS = (90.0, 165.0)
"""Turning angles of the shipped set-ups [deg]."""
LEAD_OUT = 2.0
"""Straight wall past the arc, in jet sizes [-]: the sheet leaves the wall along its exit tangent."""
LEAD_IN = 3.0
"""Straight wall between the inlet plane and the arc, in jet sizes [-]. The arc's pressure
(ρ V² b / R on the wall) reaches upstream; an inlet that imposes V at zero pressure inside that
reach pushes the water against it and feeds the sheet energy, so that it leaves faster than the
jet (docs/validation.md). In potential flow in a channel of width b the slowest disturbance
decays like exp(−π x / b) upstream: 1e-4 at 3 b."""
FEED = 1.5
"""Length of the lead-in, from the inlet plane, that is the **feed wall** rather than the vane,
in jet sizes [-]. The feed wall carries the jet from its inlet; being flat and along the jet,
with walls that push along their normals and are free-slip for the viscosity, it takes no
force along the jet, and the vane's force is that of the rest. Keeping it a body of its own
lets a refinement zone (``refine``) start past the inlet, as it must, and still hold the whole
body whose force is measured."""
WIDTH_3D = WIDTH_OVER_JET
"""Width W of the 3D trough between its side walls, in jet diameters [-]: a Pelton bucket's
width B / d_j (:data:`geometry.bucket.WIDTH_OVER_JET`, thesis §6.1.2), over which the sheet
spreads to the thickness of a bucket's film, π d / (4 W) = 0.25 d."""
SIDE_HEIGHT = 1.5
"""Height of the trough's side walls above the wetted surface, in jet diameters [-]. On the
arc the centrifugal acceleration V²/R presses the water to the floor; water that the spreading
sheet throws up a side wall at a lateral speed v_z climbs R v_z² / (2 V²) at most, 1.25 d for
v_z = V, so it does not spill over."""
FREE_WIDTH_3D = 5.0
"""Width of the 3D vane without side walls, in jet diameters [-]: room for the sheet to spread.
The arc's pressure ρ V² t / R on a sheet of thickness t spreads it at up to V (2 t / R)^½
across the vane; over the arc's length of 7 d it fans out beyond 5 d, and half the jet's flow
ran off the sides before the gate at jet/dp = 10 (``docs/validation.md``)."""
GATE = (0.5, 1.5)
"""Exit gate past the lead-out's end along the exit direction, in jet sizes [-]."""
OUTLET = 2.0
"""Outlet plane past the lead-out's end, in jet sizes [-]."""
T_END = 4.0
"""Simulated time in transit times T = (inlet to gate) / V [-]."""
WINDOW = (2.0, 4.0)
"""Interval of t/T over which the outflow and the force are averaged [-]."""
OUTPUT_DT = 0.05
"""Write interval in transit times [-]."""
ALPHA = 0.0
"""Artificial viscosity coefficient [-]: none, the Riemann fluxes carry the dissipation."""
PHYSICS = {**bucket_scene.WALL_SETTINGS, "gravity": (0.0, 0.0, 0.0), "riemann": {"wall_limiter": math.inf, "wall_limiter_where": "tension"},
           "density_diffusion": False, "smooth_walls": True, "wall_curvature": True, "density_out": "exclude"}
"""The case's deviations from :class:`sph.Physics`' defaults: the bucket cases' walls, made
smooth (``smooth_walls``: their pressure along their normals), no gravity, spray particles
stretched out of the density band removed and counted rather than stopping the run
(DualSPHysics' RhopOut), and the low-dissipation scheme chosen on this case
(docs/validation.md, "Vane"): the Riemann fluxes of Zhang, Hu & Adams (2017) with their limiter
between fluid particles, the full acoustic answer against walls where the water at the wall is
in tension (``wall_limiter`` = inf, ``wall_limiter_where`` = "tension"), and no delta-SPH
(their continuity flux diffuses the density). A curved wall sampled on the lattice is a
staircase at the scale of dp, and with the full kernel gradient it brakes the sheet sliding
over it: in 3D at jet/dp = 5 the sheet kept 0.374 of its speed, with smooth walls 0.773. A
sheet one or two particles thick spreads into tension, which an Adami wall does not push
against; with the limiter against walls it then sank into the arc (3D, jet/dp = 10), with the
full acoustic answer there it does not. Applied to every wall pair (``"always"``) that answer
also pushed where the water's pressure already did, and cost speed: in 2D the sheet keeps
0.974 and 1.003 of its speed at jet/dp = 5 and 10 with the answer kept to tension, against
0.941 and 0.993 always, 0.843 and 0.971 with the limited, rough walls and 0.842 and 0.917 with
the bucket cases' alpha = 0.1 and delta-SPH; in 3D at jet/dp = 10 0.827 against 0.815 always,
where the rough walls stopped. Kept to tension it also leaves a stagnation flow alone, where
applied always it carried part of the wall's load (the jet on a plate read its stagnation
pressure 16-39 % low, docs/stability.md). The walls carry the film's centripetal load
(``wall_curvature``): the water's own pressure is about zero in a film one or two particles
thick, so without it the trough's film sank into the arc at jet/dp = 10 with the acoustic
answer kept to tension; with it that run goes through and keeps 0.877 (0.806 at jet/dp = 5,
against 0.741 without), and the 2D sheet 0.989 and 1.007 at jet/dp = 5 and 10. Particle
shifting stays an option
(``physics.shifting``): at jet/dp = 5 it pushed particles of a sheet five particles thick into
the wall, at 20 it put energy in."""
NU_WATER = 1.0e-6
"""Kinematic viscosity of water at 20 °C [m²/s], for the boundary-layer estimate."""
DIMS = (2, 3)
DEFAULT_DP = {2: JET_SIZE / 10, 3: JET_SIZE / 10}
"""Default particle spacing [m]: jet/dp = 10."""
DP_SERIES = {2: (JET_SIZE / 5, JET_SIZE / 10, JET_SIZE / 20, JET_SIZE / 40), 3: (JET_SIZE / 5, JET_SIZE / 10, JET_SIZE / 20)}
"""Spacings of the resolution study [m]: jet/dp = 5, 10, 20, 40 (2D), 5, 10, 20 (3D)."""
EXTENTS = ((JET_SIZE, "jet size"),)
METRIC = "1 - w2/w1: the speed the turned sheet loses, the mean speed of the outflow in the exit gate over the jet speed"
REFERENCE = "inviscid momentum balance: w2 = w1, beta = beta_v, F = rho Q (V - w2 cos beta, -w2 sin beta) (Furnes 2013, eq. 3.1.4)"
SUMMARY = "jet turned by a fixed curved vane (2D, 3D): outlet speed ratio, outflow angle, force, energy lost (the film benchmark)"

COLUMNS = {
    "t_s": "simulated time [s]",
    "t_T": "time in transit times [-]",
    "gate_particles": "main-flow particles in the exit gate [-]",
    "outflow_angle_deg": "mean deflection of the outflow from the jet [deg] (NaN while the gate is empty)",
    "speed_ratio": "mean speed of the outflow over the jet speed, w2/w1 [-]",
    "energy_ratio": "mean squared speed of the outflow over the jet's [-]",
    "gate_flow_ratio": "volume flow through the gate over the jet's [-]",
    "force_x_N": "force of the water on the vane along the jet, mean over the last write interval [N] (N/m in 2D)",
    "force_y_N": "force across the jet [N] (N/m in 2D)",
}


def vane_geometry(dim, turning, sides=False):
    """The vane of the case for ``turning`` [deg] (3D: the trough :data:`WIDTH_3D` wide between
    side walls :data:`SIDE_HEIGHT` high, or without ``sides`` :data:`FREE_WIDTH_3D` wide)."""
    from geometry.vane import CurvedVane

    d = JET_SIZE
    return CurvedVane(radius=RADIUS_RATIO * d, turning_deg=turning, lead_in=LEAD_IN * d, lead_out=LEAD_OUT * d,
                      width=None if dim == 2 else (WIDTH_3D if sides else FREE_WIDTH_3D) * d,
                      side_height=SIDE_HEIGHT * d if dim == 3 and sides else None)


def vane_scene(dim, dp, vane, speed, duration, h_over_dp, half):
    """The scene: the vane's wall, the jet's inlet at the lead-in's start, outlets past the exit.

    The wall continues upstream under the inlet's buffer, so the jet's lowest layer has a full
    wall support from its first step; that part and the lead-in's first :data:`FEED` jet sizes
    (its floor and, in 3D, the trough's side walls beside it) are the body ``feed``, the rest
    the body ``vane``. In 3D with ``half`` the plane z = 0 is a symmetry plane.

    Returns
    -------
    scene : sph.Scene
    inlet : sph.Inlet
    gate : tuple
        (end point of the lead-out [m], exit direction [-]) in the x-y plane.
    """
    from geometry.particles import boundary_particles_mesh, boundary_particles_polyline
    from sph import Inlet, Profile, Scene

    d = JET_SIZE
    layers = tank.wall_layers(h_over_dp)
    buffer = tank.buffer_layers(h_over_dp) * dp
    x_inlet = -vane.lead_in
    walled = dataclasses.replace(vane, lead_in=vane.lead_in + buffer + layers * dp)
    if dim == 2:
        walls = boundary_particles_polyline(walled.curve(0.25 * dp), dp, layers, fluid_side="left")
    else:
        walls = boundary_particles_mesh(walled.surface(0.5 * dp), dp, layers)
        if half:
            keep = walls.positions[:, 2] > 0.0
            walls = type(walls)(walls.positions[keep], walls.normals[keep], walls.volumes[keep])
    end = vane.exit_point + vane.lead_out * vane.exit_direction
    reach = end + (OUTLET * d + 2.0 * layers * dp) * vane.exit_direction
    pts = np.vstack([walls.positions[:, :2], reach[None, :], [[x_inlet - buffer - layers * dp, d]]])
    margin = (layers + 4) * dp
    lo = list(pts.min(axis=0) - margin)
    hi = list(pts.max(axis=0) + margin)
    hi[1] = max(hi[1], d + margin)
    if dim == 3:
        lo.append(0.0 if half else -0.5 * vane.width - margin)
        hi.append(0.5 * vane.width + margin)
    scene = Scene(dim=dim, dp=dp, domain_lo=tuple(lo), domain_hi=tuple(hi), symmetry_axis=2 if (dim == 3 and half) else None)
    # the feed: the floor and, in 3D, the trough's side walls over the first FEED jet sizes
    feed = (walls.positions[:, 0] < x_inlet + FEED * d) & (walls.positions[:, 1] < (SIDE_HEIGHT + 0.5) * d)
    scene.add_body("feed", walls.positions[feed, :dim], walls.normals[feed, :dim], walls.volumes[feed], track_force=False)
    scene.add_body("vane", walls.positions[~feed, :dim], walls.normals[~feed, :dim], walls.volumes[~feed])
    centre = [x_inlet, 0.5 * d] + ([0.0] if dim == 3 else [])
    inlet = Inlet(centre=tuple(centre), direction=tuple([1.0, 0.0] + [0.0] * (dim - 2)), diameter=d, profile=Profile.uniform(speed))
    scene.add_inlet(inlet, duration=duration)
    scene.add_outlet(tuple(list(end + OUTLET * d * vane.exit_direction) + [0.0] * (dim - 2)), tuple(list(vane.exit_direction) + [0.0] * (dim - 2)))
    return scene, inlet, (end, vane.exit_direction)


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, turning=TURNING, jet_speed=JET_SPEED, alpha=ALPHA, c0_factor=None,
            t_end=T_END, symmetry_plane=False, sides=False, physics=None, output_every=OUTPUT_DT):
    """Check the inputs and build the jet on the vane (:mod:`pelton_app.cases.case` protocol).

    Parameters
    ----------
    dp : float, optional
        Particle spacing [m]; must divide the jet size 0.02 m into at least 4. None takes
        :data:`DEFAULT_DP`.
    device, walls, dim
        As for every case.
    turning : float, optional
        Turning angle β_v of the vane [deg], in (0, 180).
    jet_speed : float, optional
        Jet speed V [m/s].
    alpha : float, optional
        Artificial viscosity coefficient [-] (0 by default: the Riemann fluxes dissipate).
    c0_factor : float, optional
        Speed of sound over V [-]; :class:`sph.Physics`' ``c0_factor`` if None.
    t_end : float, optional
        Simulated time in transit times [-]; it must pass the start of :data:`WINDOW`.
    symmetry_plane : bool, optional
        3D: simulate the half z > 0 with the plane z = 0 as a mirror.
    sides : bool, optional
        3D: the trough with side walls (True) or the vane open at its sides (False, the default).
        At jet/dp = 10 the trough's film thins to one particle at the middle of the arc's exit
        and sinks into the wall there (the penetration check stops the run at 1.2 T); with the
        walls' acoustic answer applied always (``physics = {"riemann": {"wall_limiter": inf,
        "wall_limiter_where": "always"}}``) it runs through (``docs/validation.md``).
    physics : dict, optional
        Overrides of the scheme's settings (:func:`pelton_app.cases.tank.physics_overrides`).
    output_every : float, optional
        Write interval in transit times [-].
    """
    from analysis.vane import boundary_layer_speed_ratio, momentum_force, turned_jet
    from sph.inlets import volume_flow

    dp, device, walls, dim = tank.check_case_inputs(dp, device, walls, dim, DIMS, DEFAULT_DP, EXTENTS)
    c0_factor = tank.check_c0_factor(c0_factor)
    overrides = tank.physics_overrides(physics)
    alpha = check_number("alpha", alpha, "-", inclusive=True)
    V = check_number("jet_speed", jet_speed, "m/s")
    output_every = check_number("output_every", output_every, "T")
    t_end = check_number("t_end", t_end, "T")
    turning = check_number("turning", turning, "deg")
    if not turning < 180.0:
        raise VerifyInputError(f"turning = {turning} deg must lie in (0, 180)")
    if t_end < WINDOW[0] + output_every:
        raise VerifyInputError(f"t_end = {t_end} T ends before the window t/T = {WINDOW[0]:g}-{WINDOW[1]:g} starts")
    if symmetry_plane and dim != 3:
        raise VerifyInputError("symmetry_plane applies to the 3D vane only")
    if not isinstance(sides, bool):
        raise VerifyInputError(f"sides = {sides!r} must be true or false")
    if sides and dim != 3:
        raise VerifyInputError("sides (the trough's side walls) apply to the 3D vane only")
    scheme = tank.physics(walls, V, c0_factor, alpha, PHYSICS, overrides)
    vane = vane_geometry(dim, turning, sides)
    d, rho0 = JET_SIZE, scheme.rho0
    path = vane.wetted_length + GATE[1] * d
    time_unit = path / V
    scene, inlet, (end, direction) = vane_scene(dim, dp, vane, V, t_end * time_unit, scheme.h_over_dp, symmetry_plane)
    flow = volume_flow(inlet.profile, d, dim)
    gate_thickness = (GATE[1] - GATE[0]) * d
    plane_normal = [0.0, 0.0, 1.0] if dim == 3 else None

    def sample(solver):
        f = solver.fields()
        x = f.position[f.fluid, :2]
        v = f.velocity[f.fluid, :dim]
        s = (x - end) @ direction
        in_gate = (s >= GATE[0] * d) & (s < GATE[1] * d)
        t = solver.time
        out = turned_jet(v[in_gate], V, [1.0] + [0.0] * (dim - 1), plane_normal)
        volume = f.mass[f.fluid][in_gate] / rho0
        through = float(np.sum(volume * (v[in_gate, :2] @ direction)) / gate_thickness)
        if dim == 3 and symmetry_plane:
            through *= 2.0
        loads = solver.body_loads()
        force = loads.mean_force("vane", max(t - output_every * time_unit, 0.0), t) if len(loads.time) else np.full(3, np.nan)
        return {
            "t_s": t, "t_T": t / time_unit, "gate_particles": out.used, "outflow_angle_deg": out.angle_deg,
            "speed_ratio": out.speed_ratio, "energy_ratio": out.energy_ratio, "gate_flow_ratio": through / flow,
            "force_x_N": float(force[0]), "force_y_N": float(force[1]),
        }

    def summarise(solver, series):
        t = series.column("t_T")
        window = (t >= WINDOW[0] - 1e-9) & (t <= WINDOW[1] + 1e-9)
        used = series.column("gate_particles")[window]
        weights = np.where(used > 0, used, 0.0)

        def mean(name):
            values = series.column(name)[window]
            ok = np.isfinite(values) & (weights > 0)
            return float(np.average(values[ok], weights=weights[ok])) if ok.any() else math.nan

        beta, ratio, energy = mean("outflow_angle_deg"), mean("speed_ratio"), mean("energy_ratio")
        gate_flow = float(np.nanmean(series.column("gate_flow_ratio")[window])) if window.any() else math.nan
        force = solver.body_loads().mean_force("vane", WINDOW[0] * time_unit, min(WINDOW[1], t[-1]) * time_unit)
        inviscid = momentum_force(rho0, flow, V, turning)
        measured_beta = momentum_force(rho0, flow, V, beta) if np.isfinite(beta) else np.full(2, np.nan)
        balance = momentum_force(rho0, flow, V, beta, ratio * V) if np.isfinite(beta * ratio) else np.full(2, np.nan)
        thickness = d if dim == 2 else flow / (V * vane.width)
        real_water = boundary_layer_speed_ratio(V, vane.wetted_length, thickness, NU_WATER)
        warnings = []
        if np.isfinite(gate_flow) and gate_flow < FLOW_THROUGH_GATE:
            warnings.append(f"only {gate_flow:.2f} of the jet's flow passes the exit gate: the outflow figures hold for that share")
        error = 1.0 - ratio if np.isfinite(ratio) else math.nan
        final = solver.fields()
        return VerifyResult.of_run(
            NAME, METRIC, REFERENCE, error, solver, device, len(final.pid),
            extras={
                "dim": dim, "walls": walls, "dp": dp, "jet_over_dp": round(d / dp), "turning_deg": turning, "alpha": alpha,
                "c0_over_V": c0_factor, "symmetry_plane": bool(symmetry_plane),
                "sides": sides, "width_m": vane.width, "window_t_T": list(WINDOW),
                "w2_over_w1": json_number(ratio), "outflow_angle_deg": json_number(beta),
                "outflow_angle_error_deg": json_number(beta - turning), "energy_ratio": json_number(energy),
                "energy_lost": json_number(1.0 - energy), "gate_flow_ratio": json_number(gate_flow),
                "force_N": [float(force[0]), float(force[1])],
                "force_ratio": json_number(force[0] / measured_beta[0]),
                "force_ratio_inviscid": json_number(force[0] / inviscid[0]),
                "force_balance_ratio": json_number(force[0] / balance[0]),
                "w2_over_w1_real_water": real_water,
                "wetted_length_m": vane.wetted_length,
                "fluid_particles": int(np.count_nonzero(final.fluid)),
                "removed": solver.removed,
                "penetration_worst": solver.penetration_worst,
                "warnings": warnings,
            },
        )

    settings = {"dp": dp, "dim": dim, "walls": walls, "device": device, "turning": turning, "jet_speed": V, "alpha": alpha,
                "c0_factor": c0_factor, "t_end": t_end, "symmetry_plane": bool(symmetry_plane), "sides": sides, "physics": dict(physics or {}),
                "output_every": output_every}
    return Prepared(NAME, scene, scheme, t_end * time_unit, output_every * time_unit, sample, summarise, settings)


def run(dp=None, device="cpu", walls="adami", dim=None, **options):
    """Run the jet on the vane (:func:`prepare`'s options) and summarise it."""
    return drive(prepare(dp, device, walls, dim, **options), device)


FLOW_THROUGH_GATE = 0.9
"""Share of the jet's flow below which the exit gate does not see the outflow [-]."""
SPEED_LOSS_TOLERANCE = 0.10
"""Largest speed loss 1 − w₂/w₁ a run is accepted with [-]: a sheet that loses more than a tenth
of its speed on one turn takes a Pelton bucket's film far from the few per cent that friction
costs real water (:func:`analysis.vane.boundary_layer_speed_ratio`)."""
FORCE_BALANCE_TOLERANCE = 0.05
"""Largest difference between the vane's force and the momentum balance of its measured outflow [-]."""


def checks(result, settings):
    """The run's checks beyond its error: the force against the momentum balance of its outflow,
    the share of the flow the gate sees, from a result or its stored dict."""
    extras = getattr(result, "extras", result)
    balance = finite_number(extras.get("force_balance_ratio"))
    flow = finite_number(extras.get("gate_flow_ratio"))
    return [
        Check("force", balance, f"within {FORCE_BALANCE_TOLERANCE:g} of 1", balance is not None and abs(balance - 1.0) <= FORCE_BALANCE_TOLERANCE,
              "vane force over the momentum balance of the measured outflow [-]"),
        Check("flow", flow, f">= {FLOW_THROUGH_GATE:g}", flow is not None and flow >= FLOW_THROUGH_GATE, "share of the jet's flow through the exit gate [-]"),
    ]


ACCEPTANCE = Acceptance(error=SPEED_LOSS_TOLERANCE, checks=checks)


QUANTITIES = {
    "t_s": ("s", False), "t_T": ("", False), "gate_particles": ("", False), "outflow_angle_deg": ("deg", False), "speed_ratio": ("", False),
    "energy_ratio": ("", False), "gate_flow_ratio": ("", False), "force_x_N": ("N", True), "force_y_N": ("N", True),
    "dp": ("m", False), "turning_deg": ("deg", False), "w2_over_w1": ("", False), "w2_over_w1_real_water": ("", False),
    "outflow_angle_error_deg": ("deg", False), "energy_lost": ("", False), "force_ratio": ("", False), "wetted_length_m": ("m", False),
}
"""Units of the columns and result keys (pint text) and which are per metre of span in 2D
(:mod:`pelton_app.presentation`)."""
HEADLINE = (
    ("w2_over_w1", "outlet speed ratio w2/w1", "w2_over_w1_real_water", "real water's boundary layers on this vane"),
    ("outflow_angle_deg", "outflow angle", "turning_deg", "the vane's turning angle"),
    ("energy_lost", "share of the jet's energy lost", None, ""),
    ("force_ratio", "force along the jet / momentum balance with the measured outflow angle", 1.0, "momentum balance"),
)
"""The rows the report opens with (:mod:`pelton_app.presentation`)."""
TIME_UNIT = "T"
"""Unit of ``t_end`` and ``output_every``: the jet's transit time over the vane."""
