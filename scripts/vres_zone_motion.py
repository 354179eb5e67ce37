"""Still water with a refinement zone moving through it: the water's mass and speed.

    python3 scripts/vres_zone_motion.py [OUT.jsonl]

Three motions of a zone 0.4 m square (coarse dp 20 mm, fine 10 mm, no gravity, c0 = 5 m/s,
CPU): a translation along x at 0.5 m/s for 0.8 s through a block 1.6 x 0.4 m that it spans,
an oblique translation at (0.4, 0.3) m/s for 0.4 s and a rotation at 2 rad/s about its centre
for 0.8 s inside a block 1.6 x 0.8 m. Water at rest must stay at rest and keep its mass
(:meth:`sph.vres.RefinedSolver.owned_mass`) while the zone's faces take it in and let it out;
a turning or oblique zone's corners take particles in and let them out again within half a
cell. Appends one JSON line per motion to docs/results/variable-resolution.jsonl (or OUT.jsonl).
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from pelton_app.study import code_commit
from sph import Motion, Physics, Scene
from sph.vres import RefinedSolver, Zone, lattice_sites

DP = 0.02
SAMPLES = 8
MOTIONS = (
    ("translation along x", ((0.0, 0.0), (1.6, 0.4)), ((0.2, -0.1), (0.6, 0.5)), Motion.translation((0.5, 0.0, 0.0)), 0.8, 0.5),
    ("oblique translation", ((0.0, 0.0), (1.6, 0.8)), ((0.6, 0.2), (1.0, 0.6)), Motion.translation((0.4, 0.3, 0.0)), 0.4, 0.5),
    ("rotation about its centre, inside the water", ((0.0, 0.0), (1.6, 0.8)), ((0.6, 0.2), (1.0, 0.6)),
     Motion.rotation(2.0, centre=(0.8, 0.4, 0.0)), 0.8, 2.0 * np.hypot(0.2, 0.2)),
)
"""(name, water block, zone at the start, motion, duration [s], fastest speed of the zone's surface [m/s])."""


def block(lo, hi, dp):
    """Still water filling [lo, hi] [m] on the cell-centred lattice, 0.2 m of domain around it."""
    scene = Scene(dim=2, dp=dp, domain_lo=tuple(np.subtract(lo, 0.2)), domain_hi=tuple(np.add(hi, 0.2)))
    scene.add_fluid(lattice_sites(np.asarray(lo, float), np.asarray(hi, float), dp, np.asarray(lo, float)))
    return scene


def measure(name, water, box, motion, t_end, zone_speed):
    zone = Zone(*box, motion=motion)
    refined = RefinedSolver(block(*water, DP), block(*water, DP / 2), zone, Physics(c0=5.0, gravity=(0.0, 0.0, 0.0)), cpu_threads=2)
    mass0 = refined.owned_mass()
    errors, speeds = [], []
    start = time.perf_counter()
    for k in range(1, SAMPLES + 1):
        refined.run(k * t_end / SAMPLES)
        errors.append(refined.owned_mass() / mass0 - 1.0)
        speeds.append(max(float(np.linalg.norm(f.velocity[f.kind == -1], axis=1).max()) for f in (level.fields() for level in refined.levels)))
    wall = time.perf_counter() - start
    m = motion
    return {"case": "vres-moving-zone", "run": name, "dim": 2,
            "metric": "largest |M(t)/M(0) - 1| of still water's mass (RefinedSolver.owned_mass) as the zone moves",
            "error": float(np.max(np.abs(errors))), "reference": "mass conservation; water at rest", "wall_s": wall,
            "particles": int(sum(level.n for level in refined.levels)), "buffer_sites": list(refined.n_sites), "steps": refined.steps,
            "dp_coarse": DP, "dp_fine": DP / 2, "zone": [list(box[0]), list(box[1])], "block": [list(water[0]), list(water[1])], "t_end": t_end,
            "omega_rad_s": float(np.max(np.abs(np.asarray(m.omega, float)))), "velocity_m_s": [float(v) for v in np.asarray(m.velocity, float)[0]],
            "mass_error": [float(e) for e in errors], "unpaid_mass_kg": refined.unpaid_mass,
            "max_speed_over_zone_speed": float(max(speeds)) / zone_speed,
            "note": "the transfer debits the particles the mass their cells carry across the zone's faces",
            "device": "cpu", "device_name": f"{platform.machine()}, 2 shared cores", "commit": code_commit()}


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path(__file__).resolve().parents[1] / "docs" / "results" / "variable-resolution.jsonl"
    for motion in MOTIONS:
        line = measure(*motion)
        with out.open("a") as f:
            f.write(json.dumps(line) + "\n")
        print(f"{line['run']}: mass {line['error']:.2e}, speed {line['max_speed_over_zone_speed']:.2e} of the zone's, {line['wall_s']:.0f} s", flush=True)


if __name__ == "__main__":
    main()
