"""Mean speed of the trough vane's sheet along its path at the run's end, over the jet's speed.

    python3 scripts/vane_speed_profile.py [DP_M]

Runs the 3D trough vane (half domain, side walls; ``pelton_app.cases.vane``) at spacing DP_M
(default 4 mm, jet/dp = 5) on the CPU to its end time, then bins the fluid particles: three
bins along the lead-in, then the arc in steps of 30 degrees from its start. Where the speed
falls is where the film loses its energy (docs/validation.md, "Vane").
"""

from __future__ import annotations

import sys

import numpy as np


def main(argv=None) -> None:
    from pelton_app.cases import vane
    from sph import Solver

    argv = sys.argv[1:] if argv is None else argv
    dp = float(argv[0]) if argv else 0.004
    prepared = vane.prepare(dp=dp, dim=3, symmetry_plane=True, sides=True)
    solver = Solver(prepared.scene, prepared.physics)
    solver.run(prepared.t_end)
    f = solver.fields()
    x, v = f.position[f.fluid], f.velocity[f.fluid]
    speed = np.linalg.norm(v, axis=1) / vane.JET_SPEED
    radius = vane.RADIUS_RATIO * vane.JET_SIZE
    rel = x[:, :2] - np.array([0.0, radius])  # from the arc's centre; the arc starts at the origin
    on_lead_in = (x[:, 0] < 0.0) & (x[:, 1] < radius)
    distance = np.hypot(rel[:, 0], rel[:, 1])
    angle = np.degrees(np.arctan2(rel[:, 0], -rel[:, 1])) % 360.0
    bins = [(f"lead-in x = {lo:+.2f} to {hi:+.2f} m", on_lead_in & (x[:, 0] >= lo) & (x[:, 0] < hi)) for lo, hi in ((-0.06, -0.04), (-0.04, -0.02), (-0.02, 0.0))]
    near_arc = (distance > radius - 1.5 * vane.JET_SIZE) & (distance < radius + 0.5 * vane.JET_SIZE) & ~on_lead_in
    bins += [(f"arc {a:3d}-{a + 30:3d} deg", near_arc & (angle >= a) & (angle < a + 30)) for a in range(0, int(vane.TURNING), 30)]
    print(f"trough vane, dp = {dp:g} m (jet/dp = {vane.JET_SIZE / dp:g}), t = {solver.time:.4f} s")
    for name, m in bins:
        if m.any():
            print(f"{name:30s} particles {m.sum():6d}  speed/V {speed[m].mean():.3f}")


if __name__ == "__main__":
    main()
