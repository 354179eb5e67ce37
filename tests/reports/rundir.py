"""A small synthetic run directory, laid out as ``pelton simulate`` writes one.

The flow is a 2D jet falling on a plate (an impinging-jet picture, not a solution): fluid on a
lattice of spacing DP above three layers of wall particles, pressure highest at the stagnation
point, velocity turning from downwards to sideways.
"""

import csv
import json
from types import SimpleNamespace

import numpy as np

from reports.vtk import SnapshotSeries

DP = 0.002
"""Particle spacing of the synthetic snapshots [m]."""

CASE_TOML = """\
[case]
kind = "jet-plate"
name = "jet on a plate"

[jet]
diameter_m = 0.02
velocity_m_s = 5.0

[resolution]
dp_m = 0.002
"""


def jet_fields(time, spread=1.0):
    """Particle fields of the synthetic jet at ``time`` [s]; ``spread`` widens the sheet on the plate."""
    xs = np.arange(-0.06, 0.06 + 1e-9, DP)
    wall = np.array([(x, -DP * (k + 0.5)) for k in range(3) for x in xs])
    column = np.array([(x, y) for x in np.arange(-0.01, 0.01 + 1e-9, DP) for y in np.arange(0.01, 0.06, DP)])
    sheet = np.array([(x, y) for x in np.arange(-0.04 * spread, 0.04 * spread + 1e-9, DP)
                      for y in np.arange(DP / 2, 0.01, DP)])
    fluid = np.vstack([column, sheet])
    r = np.hypot(fluid[:, 0], fluid[:, 1])
    u = 5.0
    pressure = 0.5 * 1000.0 * u**2 * np.exp(-(r / 0.012) ** 2)
    turn = np.clip(1.0 - fluid[:, 1] / 0.015, 0.0, 1.0)
    velocity = np.column_stack([np.sign(fluid[:, 0]) * u * turn, -u * (1.0 - turn)])
    position = np.vstack([fluid, wall])
    n_fluid, n = len(fluid), len(fluid) + len(wall)
    return SimpleNamespace(
        pid=np.arange(n),
        time=time,
        dim=2,
        position=position,
        velocity=np.vstack([velocity, np.zeros((len(wall), 2))]),
        density=np.full(n, 1000.0),
        pressure=np.concatenate([pressure, np.zeros(len(wall))]),
        mass=np.full(n, 1000.0 * DP**2),
        kind=np.concatenate([np.full(n_fluid, -1), np.zeros(len(wall), dtype=int)]),
    )


def summary(status="finished", convergence=True):
    """A summary.json object with curves, scalar extras with references, health and versions."""
    theta = np.linspace(0.0, 180.0, 19)
    result = {
        "case": "jet-plate",
        "metric": "stagnation pressure p / (rho U^2) against 1/2",
        "error": 0.034,
        "reference": "Bernoulli stagnation pressure, p = rho U^2 / 2",
        "wall_s": 12.5,
        "particles": 1234,
        "steps": 4321,
        "device": "cpu",
        "dim": 2,
        "walls": "adami",
        "dp": DP,
        "force_y_N": 98.2,
        "force_y_N_reference": 100.0,
        "mean_ratio": 0.517,
        "penetrating": None,
        "window_tU_L": [2.0, 4.0],
        "warnings": ["near-wall pressure differs from the probe's by 0.3 p_s"],
        "notices": ["2D section: a check of the scheme's machinery, not a prediction of the 3D flow"],
        "profile": {"r_d": [0.1, 0.2], "Pw_Ps": [0.9, 0.7]},
        "curves": [
            {
                "name": "cp_theta",
                "title": "wall pressure coefficient along the bucket",
                "x_label": "position angle θ [deg]",
                "y_label": "Cp [-]",
                "series": [
                    {"label": "SPH", "x": theta.tolist(), "y": np.cos(np.radians(theta) / 2).tolist(), "style": "line"},
                    {"label": "measured (thesis)", "x": theta[::3].tolist(),
                     "y": (np.cos(np.radians(theta[::3]) / 2) * 0.95).tolist(), "style": "points"},
                ],
            },
            {
                "name": "film",
                "title": "film thickness",
                "x_label": "arc length s [m]",
                "y_label": "film thickness h [m]",
                "series": [{"label": "SPH", "x": [0.0, 0.01, 0.02, 0.03], "y": [0.004, 0.003, None, 0.0025]}],
            },
        ],
    }
    if convergence:
        result["convergence"] = {"rows": [
            {"dp": 0.004, "error": 0.12, "wall_s": 1.5, "particles": 300},
            {"dp": 0.002, "error": 0.05, "wall_s": 6.0, "particles": 1200},
            {"dp": 0.001, "error": 0.021, "wall_s": 30.0, "particles": 4800},
        ]}
    return {
        "case": "jet-plate",
        "name": "jet on a plate",
        "description": "A 2D water jet falling on a flat plate; stagnation pressure against Bernoulli.",
        "result": result,
        "settings": {"dp_m": DP, "jet": {"diameter_m": 0.02, "velocity_m_s": 5.0}, "walls": "adami"},
        "presentation": {
            "headline": [
                {"name": "mean_ratio", "label": "stagnation pressure p_s / (ρ U0² / 2)"},
                {"name": "force_y_N", "label": "plate force", "reference": "force_y_N_reference", "against": "momentum flux ρ Q U0"},
            ],
            "units": {"force_y_N": "N/m_span", "force_x_N": "N/m_span", "dp": "m"},
            "error": {"relative": True},
            "main_chart": "film",
            "settings_units": {"dp_m": "m", "jet.diameter_m": "m", "jet.velocity_m_s": "m/s"},
        },
        "verdict": {"status": "flagged", "reason": "near-wall pressure differs"},
        "wall_s": 13.1,
        "device": "cpu",
        "particles": 1234,
        "steps": 4321,
        "started_at": "2026-12-12T09:00:00+00:00",
        "finished_at": "2026-12-12T09:00:13+00:00",
        "status": status,
        "cause": None if status == "finished" else "stopped by the user (Ctrl-C)",
        "versions": {"pelton": "0.1.0", "warp": "1.9.0", "python": "3.11.2"},
        "health": {"checks": "passed", "mass_drift": 1.2e-7, "max_density_ratio": 1.013},
    }


def write_run(directory, status="finished", convergence=True):
    """Write a run directory with case.toml, summary.json, timeseries.csv and two snapshots."""
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "case.toml").write_text(CASE_TOML)
    (directory / "summary.json").write_text(json.dumps(summary(status, convergence), indent=2))
    t = np.linspace(0.0, 0.02, 41)
    columns = {
        "t_s": t,
        "tU_L": 250.0 * t,
        "force_x_N": 0.5 * np.sin(400 * t),
        "force_y_N": 100.0 * (1.0 - np.exp(-t / 0.003)),
        "p_stagnation_rhoU2": 0.5 * (1.0 - np.exp(-t / 0.002)),
        "p_wall_rhoU2": 0.45 * (1.0 - np.exp(-t / 0.002)),
        "mass_fluid_kg": 1.0 + 1e-7 * t,
        "fluid_particles": np.round(500 + 20000 * t),
        "steps": np.round(2e5 * t + 3e6 * t**2),
        "wall_s": 600.0 * t + 0.1,
    }
    with open(directory / "timeseries.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        writer.writerows(zip(*columns.values()))
    series = SnapshotSeries(directory / "snapshots")
    series.write(jet_fields(0.01, spread=0.6))
    series.write(jet_fields(0.02))
    return directory
