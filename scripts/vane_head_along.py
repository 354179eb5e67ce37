"""The film's speed and total head along the path of the 3D trough vane (where it loses them).

    python scripts/vane_head_along.py JET_OVER_DP TURNING_DEG [T_OVER_T ...]

Runs the ``vane`` case in 3D (trough, half domain, the case's scheme) on the CPU to each instant
t/T given (default 3, inside the window of ``pelton verify vane``) and prints one JSON line: for
bins half a jet diameter long along the wetted curve (s = 0 at the arc's start, negative on the
lead-in), the film's particles (within 0.75 d of the curve), their mean speed over V and their
mean total head (p/rho0 + |v|^2/2) / (V^2/2).

In steady inviscid flow with no gravity the head is V^2/2 on every streamline (Bernoulli), so
its fall along the path is the loss itself, where the speed alone also falls where the curved
wall's pressure holds the film (the round jet's speed falls by a tenth as it meets the arc with
its head intact).
"""

from __future__ import annotations

import json
import sys

import numpy as np
from scipy.spatial import cKDTree


def head_along(jet_over_dp: int, turning: float, instants=(3.0,)) -> dict:
    import warp as wp

    wp.config.quiet = True
    from pelton_app.cases import vane
    from pelton_app.study import code_commit
    from pelton_app.warp_start import device_name
    from sph import Solver

    d, V = vane.JET_SIZE, vane.JET_SPEED
    prepared = vane.prepare(dp=d / jet_over_dp, dim=3, turning=turning, sides=True, symmetry_plane=True)
    geo = vane.vane_geometry(3, turning, True)
    solver = Solver(prepared.scene, prepared.physics, device="cpu")
    T = (geo.wetted_length + vane.GATE[1] * d) / V
    curve = geo.curve(0.01 * d)
    s_curve = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))]) - geo.lead_in
    tree = cKDTree(curve)
    edges = np.arange(-geo.lead_in, geo.arc_length + geo.lead_out + 1e-9, 0.5 * d)
    profiles = []
    for t_T in instants:
        solver.run(t_T * T)
        f = solver.fields()
        x, v, p = f.position[f.fluid], f.velocity[f.fluid], f.pressure[f.fluid]
        depth, k = tree.query(x[:, :2])
        speed = np.linalg.norm(v, axis=1)
        head = (p / prepared.physics.rho0 + 0.5 * speed**2) / (0.5 * V**2)
        film = depth < 0.75 * d
        which = np.digitize(s_curve[k], edges)
        rows = []
        for b in range(1, len(edges)):
            m = film & (which == b)
            if m.sum() > 3:
                rows.append({"s_over_d": round(float(edges[b - 1] / d), 2), "particles": int(m.sum()), "speed_over_V": float(speed[m].mean() / V),
                             "head_ratio": float(head[m].mean()), "depth_over_d": float(np.median(depth[m]) / d)})
        profiles.append({"t_T": t_T, "bins": rows})
    return {"case": "vane", "probe": "film speed and total head along the path", "dim": 3, "sides": True, "symmetry_plane": True,
            "jet_over_dp": jet_over_dp, "turning_deg": turning, "arc_over_d": geo.arc_length / d, "lead_in_over_d": geo.lead_in / d,
            "lead_out_over_d": geo.lead_out / d, "steps": solver.steps, "wall_s": solver.wall_s, "device": "cpu", "device_name": device_name("cpu"),
            "commit": code_commit(), "profiles": profiles}


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    print(json.dumps(head_along(int(args[0]), float(args[1]), tuple(float(a) for a in args[2:]) or (3.0,))))
