r"""Case ``runner``: the efficiency curve of a runner sector against Euler theory.

One operating point (``prepare``, what ``pelton simulate`` runs) is a sector of the runner under
the jet (:mod:`pelton_app.cases.bucket_rotating`): in 3D :data:`SECTOR` buckets one after the
other at the runner's spacing, the middle one cut off by its neighbours as in the whole runner,
its passage integral giving the runner's mean torque; in 2D the moving bucket section, whose
flow stands for the whole runner's (all the jet's water is caught at the same specific work).

``run`` sweeps the speed ratio φ = u / V_j over :data:`PHIS` and compares the SPH efficiency
curve with Euler's η = 2 (1 − cos β) φ (C_v − φ) (thesis eq. 3.1.6), with the relative outflow
angle β measured at each point and with the bucket's design β. The peaks: the vertex of the
least-squares parabola through the SPH points (the form of the Euler curve at constant β; the
best point where the vertex falls outside the sweep), and the maximum of the Euler curve with the
measured β(φ) interpolated between the points. Efficiencies are on the jet's kinetic power
(C_v = 1, φ on V_j); with a nozzle coefficient C_v, φ on √(2 g H) is C_v φ and the efficiency
on ρ g Q H is C_v² η (reported as ``phi_head`` and ``efficiency_head`` for C_v = :data:`CV`).

``error`` is the relative difference of the SPH peak efficiency from Euler's peak with the
measured β; ``torque_balance_difference`` the largest relative difference over the sweep between
the body torque and the momentum-balance torque.

References
----------
K. Furnes (2013). Flow in Pelton turbines. MSc thesis, NTNU, §3.1, eq. 3.1.6, and §9.4.1.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from pelton_app.cases import bucket_rotating
from pelton_app.cases.result import VerifyInputError, VerifyResult

NAME = "runner"
SECTOR = 3
"""3D: buckets of the sector [-]."""
PHIS = (0.3, 0.4, 0.47, 0.55, 0.7)
"""Speed ratios of the efficiency curve [-]: about Euler's optimum phi = C_v / 2
(:func:`analysis.turbine.optimum_speed_ratio`), where a parabola through them finds the peak."""
CV = 0.97
"""Nozzle velocity coefficient for the head-based figures [-] (thesis §3.1: 2-8 % nozzle loss)."""
DIMS = bucket_rotating.DIMS
DEFAULT_DP = bucket_rotating.DEFAULT_DP
DP_SERIES = bucket_rotating.DP_SERIES
EXTENTS = ()
COLUMNS = bucket_rotating.COLUMNS
PHYSICS = bucket_rotating.PHYSICS
"""Its deviations from :class:`sph.Physics`' defaults: those of the ``bucket-rotating`` runs it is made of."""
METRIC = "relative difference of the SPH peak efficiency from Euler's peak 2 (1 - cos beta) phi (1 - phi) with the measured relative outflow angle"
REFERENCE = "Euler turbine equation, eq. 3.1.6 of Furnes (2013), NTNU MSc thesis; the thesis proposed this case (§9.4.1)"
SUMMARY = "efficiency against phi of a runner sector (3D) or moving bucket section (2D) against Euler theory; two torque estimates"
QUANTITIES = {**bucket_rotating.QUANTITIES, "peak_phi": ("", False), "peak_efficiency": ("", False), "theory_peak_phi": ("", False),
              "theory_peak_efficiency": ("", False), "theory_peak_phi_design": ("", False), "theory_peak_efficiency_design": ("", False)}
"""Units of the columns and result keys: those of ``bucket-rotating`` (one operating point) and
of the sweep's peak (:mod:`pelton_app.presentation`)."""
HEADLINE = (
    ("peak_efficiency", "peak hydraulic efficiency η", "theory_peak_efficiency", "Euler's peak with the simulated β"),
    ("peak_efficiency", "peak hydraulic efficiency η", "theory_peak_efficiency_design", "Euler's peak with the design β"),
    ("peak_phi", "speed ratio φ = u / V_j at the peak", "theory_peak_phi", "Euler's, with the simulated β"),
    *bucket_rotating.HEADLINE,
)
"""The rows the report opens with: the sweep's peak (``pelton verify runner``) or one operating
point (``pelton simulate``); a result shows the rows whose keys it holds."""
MAIN_CHART = "efficiency_phi"
VERDICT_CASE = bucket_rotating.NAME
"""The case whose acceptance judges a ``pelton simulate`` run of this case: one operating point,
a ``bucket-rotating`` run of the sector (the sweep itself has no acceptance)."""


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, preset=None, bucket=None, stl=None, stl_units="m", stl_jet_axis="-y",
            stl_radial_axis="+z", stl_origin=None, phi=bucket_rotating.PHI, rpm=None,
            jet_speed=bucket_rotating.JET_SPEED, jet_diameter=bucket_rotating.JET_DIAMETER, pitch_ratio=bucket_rotating.PITCH_RATIO,
            n_buckets=None, sector=SECTOR, profile="uniform", alpha=bucket_rotating.ALPHA, c0_factor=None,
            t_end=None, symmetry_plane=False, physics=None):
    """One operating point of the runner sector (see :func:`pelton_app.cases.bucket_rotating.prepare`)."""
    return bucket_rotating.prepare(dp, device, walls, dim, preset=preset, bucket=bucket, stl=stl, stl_units=stl_units, stl_jet_axis=stl_jet_axis,
                                   stl_radial_axis=stl_radial_axis, stl_origin=stl_origin, phi=phi, rpm=rpm, jet_speed=jet_speed, jet_diameter=jet_diameter,
                                   pitch_ratio=pitch_ratio, n_buckets=n_buckets, sector=sector, profile=profile, alpha=alpha,
                                   c0_factor=c0_factor, t_end=t_end, symmetry_plane=symmetry_plane, physics=physics, name=NAME)


def peak_of_parabola(phi, eta):
    """Vertex (φ, η) of the least-squares parabola through the points; the best point if the
    parabola opens upwards or its vertex lies outside the points' range.

    >>> x = np.array([0.3, 0.4, 0.5, 0.6, 0.7])
    >>> [round(v, 6) for v in peak_of_parabola(x, 4 * x * (1 - x))]
    [0.5, 1.0]
    """
    phi, eta = np.asarray(phi, float), np.asarray(eta, float)
    a, b, c = np.polyfit(phi, eta, 2)
    if a < 0.0:
        vertex = -b / (2.0 * a)
        if phi.min() <= vertex <= phi.max():
            return float(vertex), float(np.polyval([a, b, c], vertex))
    k = int(np.argmax(eta))
    return float(phi[k]), float(eta[k])


def plan(dp=None, device="cpu", walls="adami", dim=None, *, phis=PHIS, refine=None, **options):
    """The sweep as a :class:`~pelton_app.cases.case.Plan`: one prepared operating point per φ,
    combined by :func:`sweep_result` (arguments as for :func:`run`); its points step together on
    a GPU (:func:`pelton_app.cases.case.run_plans`). ``refine = [lo, hi]`` runs every point with
    that refinement zone (:mod:`pelton_app.cases.refinement`), moving with its buckets."""
    from pelton_app.cases import refinement
    from pelton_app.cases.case import Plan

    phis = sorted(float(p) for p in phis)
    if len(phis) < 3:
        raise VerifyInputError(f"phis needs at least 3 speed ratios for a peak (got {len(phis)})")
    if "phi" in options or "rpm" in options:
        raise VerifyInputError("the runner sweep sets phi itself: give phis = [...]")
    if refine is None:
        points = [prepare(dp, device, walls, dim, phi=phi, **options) for phi in phis]
    else:
        base = {"dp": dp, "device": device, "walls": walls, "dim": dim, **options}
        points = [refinement.prepare(sys.modules[__name__], {**base, "phi": phi}, refine) for phi in phis]
    return Plan(points, lambda results, wall_s=None: sweep_result(phis, results, device, wall_s))


def run(dp=None, device="cpu", walls="adami", dim=None, *, phis=PHIS, **options):
    """Sweep φ, and compare the efficiency curve with Euler theory.

    The points step together on a GPU, as many at once as fit its memory
    (:func:`pelton_app.cases.case.default_concurrency`), one after another on the CPU; a point
    that fails stops the sweep with its cause.

    Parameters
    ----------
    dp, device, walls, dim
        As for every case.
    phis : sequence of float, optional
        Speed ratios [-], at least 3.
    **options
        Options of :func:`prepare` (``phi`` excepted).

    Returns
    -------
    VerifyResult
        Extras: ``peak_phi``, ``peak_efficiency``, ``theory_peak_phi`` (Euler with the measured
        β), ``theory_peak_efficiency``, ``theory_peak_phi_design`` (C_v / 2 with C_v = 1),
        ``torque_balance_difference`` (largest over the sweep), ``points`` (one row per φ) and
        the efficiency curve.
    """
    from pelton_app.cases.case import drive_plan

    return drive_plan(plan(dp, device, walls, dim, phis=phis, **options), device)


def sweep_result(phis, results, device, wall_s=None):
    """The efficiency curve of a sweep from its operating points' results.

    Parameters
    ----------
    phis : sequence of float
        Speed ratios [-], ascending, at least 3.
    results : sequence of VerifyResult
        The result of each operating point (:func:`prepare` driven), in the order of ``phis``
        (points run apart, e.g. one process each on a GPU, are combined here).
    device : str
        Where they ran.
    wall_s : float, optional
        The wall time the points took together [s] when they stepped at the same time; the sum
        of their wall times if None (points run one after another).

    Returns
    -------
    VerifyResult
        As :func:`run`.
    """
    points = []
    for phi, r in zip(phis, results):
        x = r.extras
        points.append({"phi": phi, "efficiency": x["efficiency"], "euler_efficiency": x["euler_efficiency"], "outflow_angle_deg": x["outflow_angle_deg"],
                       "relative_speed_ratio": x.get("relative_speed_ratio"), "relative_speed_ratio_3d": x.get("relative_speed_ratio_3d"), "relative_speed_ratio_flux": x.get("relative_speed_ratio_flux"),
                       "outflow_angle_flux_deg": x.get("outflow_angle_flux_deg_mean"),
                       "torque_nm": x["torque_nm"], "torque_balance_difference": x["torque_balance_difference"], "wall_s": r.wall_s, "particles": r.particles,
                       "phi_head": CV * phi, "efficiency_head": CV**2 * x["efficiency"]})
    eta = np.array([p["efficiency"] for p in points])
    beta = np.array([p["outflow_angle_deg"] if p["outflow_angle_deg"] is not None else np.nan for p in points])
    peak_phi, peak_eta = peak_of_parabola(phis, eta)
    grid = np.linspace(phis[0], phis[-1], 401)
    ok = np.isfinite(beta)
    beta_grid = np.interp(grid, np.asarray(phis)[ok], beta[ok]) if ok.any() else np.full_like(grid, np.nan)
    euler = 2.0 * (1.0 - np.cos(np.radians(beta_grid))) * grid * (1.0 - grid)
    k = int(np.nanargmax(euler)) if np.isfinite(euler).any() else 0
    design_beta = results[0].extras["design_exit_angle_deg"]
    differences = [abs(p["torque_balance_difference"]) for p in points if p["torque_balance_difference"] is not None]
    first = results[0].extras
    curves = [{"name": "efficiency_phi", "title": "Hydraulic efficiency against the speed ratio", "x_label": "φ = u / V_j [-]", "y_label": "η [-]",
               "series": [{"label": "SPH", "x": phis, "y": eta.tolist(), "style": "points"},
                          {"label": "Euler, β from SPH", "x": grid.tolist(), "y": [None if not np.isfinite(v) else float(v) for v in euler], "style": "line"},
                          {"label": f"Euler, design β = {design_beta:g}°", "x": grid.tolist(),
                           "y": (2.0 * (1.0 - math.cos(math.radians(design_beta))) * grid * (1.0 - grid)).tolist(), "style": "line"}]}]
    theory_eta = float(euler[k]) if np.isfinite(euler[k]) else math.nan
    design_peak = 2.0 * (1.0 - math.cos(math.radians(design_beta))) * 0.25
    design_at_peak = 2.0 * (1.0 - math.cos(math.radians(design_beta))) * peak_phi * (1.0 - peak_phi)
    plausibility = bucket_rotating.plausibility_warnings(peak_phi, peak_eta, design_at_peak, None, design_beta)
    return VerifyResult(
        case=NAME, metric=METRIC, error=abs(peak_eta - theory_eta) / theory_eta if theory_eta > 0 else math.nan, reference=REFERENCE,
        wall_s=sum(r.wall_s for r in results) if wall_s is None else float(wall_s), particles=max(r.particles for r in results), steps=sum(r.steps for r in results), device=device,
        extras={
            "dim": first["dim"], "walls": first["walls"], "dp": first["dp"], "dj_over_dp": first["dj_over_dp"], "preset": first["preset"], "stl": first.get("stl"),
            "sector": first["sector"], "jet_speed_m_s": first["jet_speed_m_s"], "pitch_diameter_m": first["pitch_diameter_m"], "n_buckets": first["n_buckets"],
            "peak_phi": peak_phi, "peak_efficiency": peak_eta, "theory_peak_phi": float(grid[k]), "theory_peak_efficiency": theory_eta,
            "theory_peak_phi_design": 0.5, "theory_peak_efficiency_design": design_peak,
            "plausibility_warnings": [w.replace("η =", "the peak η =") for w in plausibility],
            "notices": [bucket_rotating.SECTION_NOTICE] if first["dim"] == 2 else [],
            "torque_balance_difference": max(differences) if differences else None,
            "torque_balance_difference_mean": float(np.mean(differences)) if differences else None,
            "cv": CV, "points": points, "curves": curves,
        },
    )
