"""Each bucket's axial torque against time in the 3D runner sector, in twenty equal intervals.

    python3 scripts/runner_torque_history.py [ACROSS] [PHI] [DEVICE] [OUT.jsonl]

Runs the three-bucket sector (half domain, the case's scheme with spray excluded) at
d_j/dp = ACROSS (default 6) and speed ratio PHI (default 0.47) on DEVICE (default cpu), and
appends one JSON line to docs/results/runner-3d-torque-history.jsonl: the interval means of each
bucket's torque [N m], its positive and negative work [N m s] and the water it turns [kg]
against the jet's mass in one passage period (or to OUT.jsonl). The runner's
efficiency is the middle bucket's work over one passage period (pelton_app.cases.runner), so a
negative share late in its passage (water it meets with its back) lowers it.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from runner_probe import FLOAT, PATH, TEXT, arguments, prepare_sector

SAMPLES = 80
"""Instants at which the water near each bucket is looked for [-]."""


def main(argv=None) -> None:
    from pelton_app.study import code_commit
    from pelton_app.warp_start import device_name
    from sph import Solver

    argv = sys.argv[1:] if argv is None else argv
    across, phi, device, out = arguments(argv, [(FLOAT, 6.0), (FLOAT, 0.47), (TEXT, "cpu"), (PATH, Path("docs/results/runner-3d-torque-history.jsonl"))])
    prepared = prepare_sector(across, phi, 3, device)
    solver = Solver(prepared.scene, prepared.physics, device=device)
    # the water each bucket turns: the fluid particles found within one kernel support of its
    # wall particles at one instant or more, sampled every SAMPLES-th of the run
    support = solver.scheme.support
    touched = {}
    start = time.perf_counter()
    for k in range(1, SAMPLES + 1):
        solver.run(prepared.t_end * k / SAMPLES)
        f = solver.fields()
        water = f.position[f.fluid]
        for b in range(len(prepared.scene.bodies)):
            near, _ = cKDTree(f.position[f.kind == b]).query(water, distance_upper_bound=support)
            hit = np.isfinite(near)
            touched.setdefault(b, {}).update(zip(f.pid[f.fluid][hit].tolist(), f.mass[f.fluid][hit].tolist()))
    wall = time.perf_counter() - start
    loads = solver.body_loads()
    edges = np.linspace(0.0, prepared.t_end, 21)
    record = {"case": "runner-torque-history", "dj_over_dp": across, "phi": phi, "t_end_s": prepared.t_end, "steps": solver.steps, "wall_s": wall,
              "device": device, "device_name": device_name(device), "interval_s": float(edges[1]), "buckets": {}}
    for name in loads.names:
        torque = loads.axial_torque(name)
        means = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            m = (loads.time >= lo) & (loads.time < hi)
            means.append(float((torque[m] * loads.dt[m]).sum() / max(loads.dt[m].sum(), 1e-300)))
        b = loads.names.index(name)
        record["buckets"][name] = {"torque_nm": means, "work_positive_nms": float((np.maximum(torque, 0.0) * loads.dt).sum()),
                                   "work_negative_nms": float((np.minimum(torque, 0.0) * loads.dt).sum()),
                                   "water_turned_kg": float(sum(touched.get(b, {}).values()))}
    record["jet_mass_per_pitch_kg"] = jet_mass_per_pitch(prepared, phi)
    record["commit"] = code_commit()
    with out.open("a") as f:
        f.write(json.dumps(record) + "\n")
    for name, b in record["buckets"].items():
        print(name, " ".join(f"{v:6.1f}" for v in b["torque_nm"]), f"  work +{b['work_positive_nms']:.3f} {b['work_negative_nms']:.3f} N m s",
              f"  water {b['water_turned_kg']:.4f} kg of a pitch's {record['jet_mass_per_pitch_kg']:.4f}")


def jet_mass_per_pitch(prepared, phi):
    """The jet's mass that one bucket of a whole runner turns in one passage period [kg]: rho Q tau,
    Q the uniform jet's flow in the half domain (the case's mirror holds the other half) and tau
    the passage period of the case's runner (:func:`analysis.torque.passage_period`)."""
    from analysis.torque import passage_period

    settings = prepared.settings
    d, v = settings["jet_diameter"], settings["jet_speed"]
    omega = phi * v / (0.5 * settings["pitch_ratio"] * d)
    return float(prepared.physics.rho0 * 0.5 * np.pi / 4.0 * d**2 * v * passage_period(omega, settings["n_buckets"]))


if __name__ == "__main__":
    main()
