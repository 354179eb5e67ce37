"""How much of its share of the jet reaches each bucket's cup, and what it leaves with.

    python3 scripts/runner_slug_capture.py [ACROSS] [PHI] [SECTOR] [OUT.jsonl] [DEVICE] [OPTIONS]

Runs the rotating bucket (half domain, the case's scheme with spray excluded) at d_j/dp =
ACROSS (default 6), speed ratio PHI (default 0.47) and SECTOR buckets (default 3) on DEVICE
(default cpu; cuda for a GPU) and appends one JSON line to
docs/results/runner-3d-slug-capture.jsonl (or OUT.jsonl). OPTIONS, a JSON object, are further
options of :func:`pelton_app.cases.bucket_rotating.prepare` (e.g. '{"bucket": {"end_shape":
"ellipsoid"}}').

In a whole runner every bucket receives the jet between its own cut and the next bucket's, the
slug rho Q tau of one bucket period tau = 2 pi / (z omega), so its torque impulse over the slug's
energy is the runner's efficiency. The script follows every jet particle:

* ``ballistic``: the bucket whose cup it would reach first flying straight on at the jet's speed
  from where it was first seen in the free jet (each of the sector's middle buckets gets one
  slug this way, the last bucket the jet's tail);
* ``entered``: the bucket whose cup it entered first in the run, the cup being the box that
  bounds the bucket's wetted surface, in the bucket's frame, looked at every write instant;
* per bucket: the particles it should get and those it got (``capture`` = got / should), the
  torque impulse over the slug's energy (``impulse_over_slug``, the efficiency a runner of such
  buckets would have), and the mean relative speed of its water in the cup over time over the
  relative inflow speed V_j (1 - phi);
* ``exit_energy``: the kinetic energy of each bucket's water at the end over the jet's, in the
  absolute frame;
* ``left_by``: per face of the cup's box (:data:`EXIT_FACES`), the particles that last left the
  cup through it and their mean relative velocity and speed then (in the bucket frame: x
  across, y against the jet, z outwards along the bucket).

The measurements and what they mean: docs/validation.md, "Runner sector (3D)".
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from runner_probe import FLOAT, INT, OPTIONS, PATH, TEXT, arguments, prepare_sector


EXIT_FACES = ("lips", "tip", "root", "opening", "back")
"""The faces of the cup's box in the bucket frame: |x| beyond the lips, z beyond the outer end
(the tip) or the inner end (the root), y above the rim (back towards the jet) or below the
cup's bottom; a particle beyond several is counted at the first of these."""


def _exit_face(x, lo, hi):
    """Index into :data:`EXIT_FACES` of the face by which each point (bucket frame [m]) lies outside the box lo-hi."""
    beyond = np.stack([np.abs(x[:, 0]) >= hi[0], x[:, 2] >= hi[2], x[:, 2] <= lo[2], x[:, 1] >= hi[1], x[:, 1] <= lo[1]], axis=1)
    return np.argmax(beyond, axis=1)


def main(argv=None) -> None:
    from pelton_app.cases import bucket_rotating
    from pelton_app.study import code_commit
    from pelton_app.warp_start import device_name
    from sph import Solver

    argv = sys.argv[1:] if argv is None else argv
    across, phi, sector, out, device, options = arguments(argv, [(FLOAT, 6.0), (FLOAT, 0.47), (INT, 3), (PATH, Path("docs/results/runner-3d-slug-capture.jsonl")),
                                                                 (TEXT, "cpu"), (OPTIONS, {})])
    d, jet_speed = bucket_rotating.JET_DIAMETER, bucket_rotating.JET_SPEED
    prepared = prepare_sector(across, phi, sector, device, options)
    layout, bucket = prepared.geometry.layout, prepared.geometry.bucket
    lo, hi = bucket.wetted_surface().bounds
    solver = Solver(prepared.scene, prepared.physics, device=device)
    steps = int(round(prepared.t_end / prepared.output_every))
    # per particle id: the bucket whose cup it entered first (-1: none yet), and where and when
    # it was first seen in the free jet (NaN: not yet)
    entered, seen_t, seen_x = np.full(0, -1), np.full(0, np.nan), np.zeros((0, 3))
    speed = {k: [] for k in range(sector)}
    # per bucket and particle: inside its cup at the last instant, and the face of the cup's box
    # it last left by (EXIT_FACES, -1: none) with its relative velocity then
    was_in = [np.zeros(0, bool) for _ in range(sector)]
    face = [np.full(0, -1) for _ in range(sector)]
    face_w = [np.zeros((0, 3)) for _ in range(sector)]
    start = time.perf_counter()
    for k in range(1, steps + 1):
        solver.run(prepared.t_end * k / steps)
        f = solver.fields()
        x_lab, v_lab, pid = f.position[f.fluid], f.velocity[f.fluid], f.pid[f.fluid]
        if pid.max() >= len(entered):
            grow = int(pid.max()) + 1 - len(entered)
            entered = np.concatenate([entered, np.full(grow, -1)])
            seen_t = np.concatenate([seen_t, np.full(grow, np.nan)])
            seen_x = np.concatenate([seen_x, np.zeros((grow, 3))])
            for j in range(sector):
                was_in[j] = np.concatenate([was_in[j], np.zeros(grow, bool)])
                face[j] = np.concatenate([face[j], np.full(grow, -1)])
                face_w[j] = np.concatenate([face_w[j], np.zeros((grow, 3))])
        free = (x_lab[:, 1] > 0.5 * d) & (v_lab[:, 1] < -0.95 * jet_speed)
        new = pid[free][np.isnan(seen_t[pid[free]])]
        seen_x[new] = x_lab[free][np.isnan(seen_t[pid[free]])]
        seen_t[new] = f.time
        for j in range(sector):
            x, w = bucket_rotating._bucket_frame(x_lab, v_lab, layout, f.time, j)
            cup = np.all((x > lo) & (x < hi), axis=1)
            first = pid[cup][entered[pid[cup]] < 0]
            entered[first] = j
            left = ~cup & was_in[j][pid]
            face[j][pid[left]] = _exit_face(x[left], lo, hi)
            face_w[j][pid[left]] = w[left]
            face[j][pid[cup]] = -1
            was_in[j][pid] = cup
            speed[j].append(float(np.linalg.norm(w[cup], axis=1).mean()) if cup.any() else None)
    f = solver.fields()
    mass = float(f.mass[f.fluid][0])
    # straight on from where each particle was first seen in the free jet
    ids = np.flatnonzero(np.isfinite(seen_t))
    t0, x0 = seen_t[ids], seen_x[ids]
    ballistic = np.full(len(ids), -1)
    for t in np.arange(t0.min(), prepared.t_end + 4.0 * d / jet_speed, 0.05 * d / jet_speed):
        flying = (ballistic < 0) & (t >= t0)
        if not flying.any():
            continue
        x = x0[flying].copy()
        x[:, 1] -= jet_speed * (t - t0[flying])
        for j in range(sector):
            xb = bucket_rotating._bucket_frame(x, np.zeros_like(x), layout, t, j)[0]
            hit = np.flatnonzero(flying)[np.all((xb > lo) & (xb < hi), axis=1) & (ballistic[flying] < 0)]
            ballistic[hit] = j
    got = entered[ids]
    loads = solver.body_loads()
    tau = 2.0 * math.pi / (layout.omega * prepared.settings["n_buckets"])
    rho = solver.physics.rho0
    slug_energy = 0.5 * rho * math.pi / 4.0 * d**2 * jet_speed**3 * tau
    ke = 0.5 * (f.velocity[f.fluid] ** 2).sum(axis=1) / (0.5 * jet_speed**2)
    final_group = entered[f.pid[f.fluid]]
    buckets = []
    for j in range(sector):
        should = int((ballistic == j).sum())
        impulse = float((loads.axial_torque(layout.bodies[j]) * loads.dt).sum())
        buckets.append({"bucket": j + 1, "ballistic": should, "entered": int((got == j).sum()),
                        "of_ballistic_entered": {str(g): int(((ballistic == j) & (got == g)).sum()) for g in range(-1, sector)},
                        "capture": int(((ballistic == j) & (got == j)).sum()) / should if should else None,
                        "impulse_Nms": impulse, "impulse_over_slug": impulse * layout.omega / slug_energy,
                        "exit_energy": float(ke[final_group == j].mean()) if (final_group == j).any() else None,
                        "left_by": {name: {"particles": int((face[j] == k).sum()),
                                           "relative_velocity_m_s": face_w[j][face[j] == k].mean(axis=0).tolist() if (face[j] == k).any() else None,
                                           "relative_speed_over_w1": float(np.linalg.norm(face_w[j][face[j] == k], axis=1).mean() / (jet_speed * (1.0 - phi)))
                                           if (face[j] == k).any() else None} for k, name in enumerate(EXIT_FACES)},
                        "cup_relative_speed": [None if s is None else s / (jet_speed * (1.0 - phi)) for s in speed[j]]})
    record = {"case": "runner-slug-capture", "dj_over_dp": across, "phi": phi, "sector": sector, "options": options, "n_buckets": prepared.settings["n_buckets"],
              "slug_particles": rho * math.pi / 4.0 * d**2 * jet_speed * tau / (2.0 * mass), "output_dt_s": prepared.output_every,
              "buckets": buckets, "steps": solver.steps, "wall_s": time.perf_counter() - start, "device": device, "device_name": device_name(device), "commit": code_commit()}
    with out.open("a") as fh:
        fh.write(json.dumps(record) + "\n")
    for row in buckets:
        print(f"bucket {row['bucket']}: should get {row['ballistic']}, got {row['entered']} (capture {row['capture']}), "
              f"impulse over the slug's energy {row['impulse_over_slug']:.3f}, exit energy {row['exit_energy']}")
    print(f"{record['wall_s']:.0f} s -> {out}")


if __name__ == "__main__":
    main()
