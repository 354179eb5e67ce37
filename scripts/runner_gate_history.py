"""The middle bucket's relative outflow through its exit gates at every write instant.

    python3 scripts/runner_gate_history.py [ACROSS] [PHI] [SECTOR] [OUT.jsonl]

Runs the rotating bucket (half domain, the case's scheme with spray excluded) at d_j/dp =
ACROSS (default 6), speed ratio PHI (default 0.47) and SECTOR buckets (default 3: the runner's
sector; 1: the bucket alone) on the CPU and appends one JSON line to
docs/results/runner-3d-gate-history.jsonl (or OUT.jsonl): per write instant the middle bucket's
torque, the gate's main-flow particle count, their mean relative outflow angle and speed, and
the same weighted by each particle's flow through the gate (pelton_app.cases.bucket_rotating).
What the gate sees while the jet feeds the cup and while the cup drains after it shows whether
the run's w2/w1 is the film's speed or the passage's.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from runner_probe import FLOAT, INT, PATH, arguments, prepare_sector


def main(argv=None) -> None:
    from pelton_app.cases import bucket_rotating
    from pelton_app.study import code_commit
    from sph import Solver

    argv = sys.argv[1:] if argv is None else argv
    across, phi, sector, out = arguments(argv, [(FLOAT, 6.0), (FLOAT, 0.47), (INT, 3), (PATH, Path("docs/results/runner-3d-gate-history.jsonl"))])
    prepared = prepare_sector(across, phi, sector)
    solver = Solver(prepared.scene, prepared.physics)
    steps = int(round(prepared.t_end / prepared.output_every))
    series = []
    start = time.perf_counter()
    for k in range(1, steps + 1):
        solver.run(prepared.t_end * k / steps)
        row = prepared.sample(solver)
        series.append({key: (None if value != value else float(value)) for key, value in row.items()})
    record = {"case": "runner-gate-history", "dj_over_dp": across, "phi": phi, "sector": sector, "relative_inflow_m_s": bucket_rotating.JET_SPEED * (1.0 - phi),
              "t_end_s": prepared.t_end, "steps": solver.steps, "wall_s": time.perf_counter() - start, "device": "cpu", "commit": code_commit(), "series": series}
    with out.open("a") as f:
        f.write(json.dumps(record) + "\n")
    print(f"d_j/dp = {across:g}, phi = {phi:g}, sector = {sector}: {len(series)} instants, {record['wall_s']:.0f} s -> {out}")


if __name__ == "__main__":
    main()
