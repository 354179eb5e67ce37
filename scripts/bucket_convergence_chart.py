"""The 3D static bucket's outflow angle and Cp error against resolution, per scheme, from the
kept runs (docs/results/bucket-static-3d.jsonl) to docs/figures/bucket_static_3d_convergence.png.

    python3 scripts/bucket_convergence_chart.py [RESULTS.jsonl] [OUT.png]

A run's scheme is named from its options: the case's own, the vane's film scheme (smooth walls,
Riemann fluxes, alpha = 0), that with the curved wall's load, and that with the walls' rows
beneath the wetted surface facing it (campaign :data:`WETTED_NORMALS`); a stopped run is marked at
its resolution; of runs at one resolution the last kept counts. The observed outflow, 142.4 deg +- 3 (Klemetsen 2010), and the Cp goal 0.03
are drawn as bands.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

JET_DIAMETER = 0.037
"""Jet diameter of the Klemetsen rig [m] (pelton_app.cases.bucket_static.DIAMETER)."""


WETTED_NORMALS = "wetted-normals-3d"
"""The campaign whose runs had the walls' rows beneath the wetted surface take its normals (a
change of the geometry, not of the options)."""


def scheme_of(run: dict) -> str:
    physics = run.get("options", {}).get("physics") or {}
    if physics.get("smooth_walls"):
        if run.get("campaign") == WETTED_NORMALS:
            return "vane's scheme + curved walls, wetted normals"
        return "vane's scheme + curved walls" if physics.get("wall_curvature") else "vane's scheme"
    return "case's scheme"


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    source = Path(argv[0] if argv else "docs/results/bucket-static-3d.jsonl")
    out = Path(argv[1] if len(argv) > 1 else "docs/figures/bucket_static_3d_convergence.png")
    runs = [json.loads(line) for line in source.read_text().splitlines() if line.strip()]
    fig, (ax_beta, ax_cp) = plt.subplots(1, 2, figsize=(10, 4))
    for name, marker in (("case's scheme", "o"), ("vane's scheme", "s"), ("vane's scheme + curved walls", "^"), ("vane's scheme + curved walls, wetted normals", "v")):
        latest = {r["dp"]: r for r in runs if scheme_of(r) == name and "failed" not in r}  # a rerun replaces
        ok = sorted(((JET_DIAMETER / dp, r) for dp, r in latest.items()), key=lambda pair: pair[0])
        if ok:
            x = [k for k, _ in ok]
            line, = ax_beta.plot(x, [r["outflow_angle_deg"] for _, r in ok], marker=marker, label=name)
            ax_cp.plot(x, [r["error"] for _, r in ok], marker=marker, color=line.get_color(), label=name)
        for r in runs:
            if scheme_of(r) == name and "failed" in r:
                ax_beta.axvline(JET_DIAMETER / r["dp"], ls=":", color="grey")
                ax_beta.annotate("stopped", (JET_DIAMETER / r["dp"], 118), rotation=90, fontsize=8, color="grey")
    ax_beta.axhspan(139.4, 145.4, color="green", alpha=0.15, label="observed 142.4° ± 3°")
    ax_beta.set(xlabel="d_j / dp [-]", ylabel="outflow angle β [deg]", title="Outflow at the exit gate")
    ax_cp.axhline(0.03, color="green", ls="--", label="goal 0.03")
    ax_cp.set(xlabel="d_j / dp [-]", ylabel="Cp RMS error at the six taps [-]", title="Wall pressure", ylim=(0, None))
    for ax in (ax_beta, ax_cp):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Static Klemetsen bucket, 3D half domain (docs/results/bucket-static-3d.jsonl)", fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
