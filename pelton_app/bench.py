"""The engine benchmark: SPHERIC benchmark 2, the 3D dam break with an obstacle.

Kleefsman, Fekken, Veldman, Iwanowski & Buchner (2005), J. Comput. Phys. 206, 363: tank
3.22 x 1.0 x 1.0 m, a water column 1.228 m long and 0.55 m high across the full width against the
far wall, and a 0.161 x 0.403 x 0.161 m box on the floor 0.6635 m from the near wall, centred in y.
Settings of the benchmark: Wendland, h = 2 dp, artificial viscosity 0.02, delta-SPH 0.1,
CFL 0.2, c0 = 10 sqrt(2 g H).

Run as ``pelton bench`` or, with only NumPy, trimesh and Warp installed,
``python3 -m pelton_app.bench --device cuda --particles 1000000``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math

import numpy as np

from pelton_app.study import code_commit
from pelton_app.warp_start import device_name

TANK = (3.22, 1.0, 1.0)
COLUMN = (1.228, 1.0, 0.55)
OBSTACLE_LO = (0.6635, 0.2985, 0.0)
OBSTACLE_SIZE = (0.161, 0.403, 0.161)


REFERENCES = (
    # (device kind, least particles, particle-steps/s, what it is)
    ("cuda", 2_500_000, 3.4e8, "DualSPHysics 5.4, SPHERIC-2 at 5 M, h = 2 dp, Verlet, one H100 (tomashalada/sph-benchmarks)"),
    ("cuda", 0, 1.31e8, "DualSPHysics 5.4, jet on a plate at 0.4 M, h = 1.73 dp, symplectic, one H100 (measured, docs/performance.md)"),
    ("cpu", 0, 2.8e5, "DualSPHysics 5.4 OpenMP, jet on a plate at 55 k, h = 1.73 dp, 2 cores of the development machine"),
)
"""The peer figures `pelton bench` prints its own beside (ratio = ours / theirs), by device kind
and size; docs/performance.md, "Against DualSPHysics"."""


def reference_for(device: str, particles: int) -> tuple[float, str]:
    """The peer figure [particle-steps/s] and its description for a run on ``device`` with
    ``particles`` particles: the first of :data:`REFERENCES` of the device's kind whose size
    the run reaches.

    >>> reference_for("cuda:0", 5_000_000)[0]
    340000000.0
    >>> reference_for("cpu", 100_000)[0]
    280000.0
    """
    kind = "cuda" if str(device).startswith("cuda") else "cpu"
    for k, least, rate, what in REFERENCES:
        if k == kind and particles >= least:
            return rate, what
    raise ValueError(f"no reference for device {device!r}")


def spheric2_dp(particles: int, h_over_dp: float = 2.0) -> float:
    """Particle spacing [m] that gives about ``particles`` particles in total (fluid + walls).

    >>> round(spheric2_dp(1_000_000), 4)
    0.0105
    """
    if particles < 1000:
        raise ValueError(f"--particles must be at least 1000 (got {particles})")
    layers = math.ceil(2.0 * h_over_dp)
    fluid_volume = COLUMN[0] * COLUMN[1] * COLUMN[2]
    wall_area = TANK[0] * TANK[1] + 2.0 * (TANK[0] + TANK[1]) * TANK[2]
    count = lambda dp: fluid_volume / dp**3 + layers * wall_area / dp**2
    lo, hi = 1e-4, 1.0
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if count(mid) > particles else (lo, mid)
    return hi


def spheric2_scene(dp: float, h_over_dp: float = 2.0):
    """The SPHERIC-2 scene at spacing ``dp`` [m]: returns (Scene, Physics)."""
    import trimesh

    from geometry.particles import boundary_particles_box, boundary_particles_mesh, fill_box
    from sph import ArtificialViscosity, DensityDiffusion, Physics, Scene

    layers = math.ceil(2.0 * h_over_dp)
    n = [max(1, round(L / dp)) for L in TANK]
    dp_x = [L / k for L, k in zip(TANK, n)]
    dp = min(dp_x)
    tank_hi = np.array(n, float) * dp
    walls = boundary_particles_box((0.0, 0.0, 0.0), tank_hi, dp, layers, open_top=True)
    column_lo = np.array([tank_hi[0] - COLUMN[0], 0.0, 0.0])
    column = fill_box(column_lo, (tank_hi[0], tank_hi[1], COLUMN[2]), dp)
    box = trimesh.creation.box(extents=OBSTACLE_SIZE)
    box.apply_translation(np.array(OBSTACLE_LO) + np.array(OBSTACLE_SIZE) / 2)
    obstacle = boundary_particles_mesh(box, dp, layers)
    fluid = column.positions
    scene = Scene(dim=3, dp=dp, domain_lo=-(layers + 1) * dp * np.ones(3), domain_hi=tank_hi + (layers + 1) * dp)
    scene.add_fluid(fluid, volumes=column.volumes)
    scene.add_body("tank", walls.positions, walls.normals, walls.volumes, track_force=False)
    scene.add_body("obstacle", obstacle.positions, obstacle.normals, obstacle.volumes, track_force=True)
    g = 9.81
    physics = Physics(
        h_over_dp=h_over_dp,
        u_max=math.sqrt(2 * g * COLUMN[2]),  # c0 = Physics' c0_factor (10) sqrt(2 g H)
        viscosity=ArtificialViscosity(0.02),
        density_diffusion=DensityDiffusion(0.1, "fourtakas"),
        cfl=0.2,
    )
    return scene, physics


def run_bench(device: str = "cpu", particles: int = 100_000, h_over_dp: float = 2.0, steps: int | None = None, **physics_changes) -> dict:
    """Time the SPHERIC-2 case; returns the ``pelton bench --json`` object (ARCHITECTURE.md).
    ``physics_changes`` override settings of :class:`sph.Physics` (e.g. ``cells_per_support``)."""
    import warp as wp

    from sph import Solver

    dp = spheric2_dp(particles, h_over_dp)
    scene, physics = spheric2_scene(dp, h_over_dp)
    physics = physics.replace(**physics_changes)
    solver = Solver(scene, physics, device=device)
    solver.run_steps(5)  # compiles, captures the step graph on CUDA, settles the first steps
    wall0, steps0 = solver.wall_s, solver.steps
    if steps is None:
        steps = 200 if wp.get_device(device).is_cuda else 20
    solver.run_steps(steps)
    wall = solver.wall_s - wall0
    n = solver.n
    done = solver.steps - steps0
    rate = n * done / wall
    name = device_name(device)
    reference, reference_what = reference_for(device, n)
    return {
        "case": "spheric2-dambreak-3d",
        "particles": int(n),
        "steps": int(done),
        "wall_s": float(wall),
        "particle_steps_per_s": float(rate),
        "device": name,
        "commit": code_commit(),
        "fluid_particles": int(scene.n_fluid),
        "dp_m": float(scene.dp),
        "h_over_dp": float(h_over_dp),
        "force_evaluations_per_s": float((1.0 if physics.integrator == "leapfrog" else 2.0) * rate),
        "integrator": physics.integrator,
        "bytes_per_particle": float(solver.device_bytes() / n),
        "simulated_s": float(solver.time),
        "cells_per_support": physics.cells_per_support,
        "trim_rows": physics.trim_rows,
        "row_masks": solver.scheme.row_masks,
        "fast_math": solver.scheme.fast_math,
        "reference_particle_steps_per_s": reference,
        "reference": reference_what,
        "ratio_to_reference": float(rate / reference),
    }


def main(argv=None) -> None:
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--particles", type=int, nargs="+", default=[100_000])
    parser.add_argument("--hdp", type=float, default=2.0)
    parser.add_argument("--steps", type=int, default=None)
    parser.add_argument("--cells-per-support", type=int, default=2)
    parser.add_argument("--integrator", nargs="+", default=["symplectic"], choices=("symplectic", "leapfrog"))
    parser.add_argument("--trim-rows", action="store_true", help="trim the neighbour loops' rows of cells to the support (Physics.trim_rows)")
    parser.add_argument("--row-masks", nargs="+", default=["auto"], choices=("auto", "on", "off"), help="the neighbour loops' rows in two passes (Physics.row_masks; auto: on for CUDA)")
    parser.add_argument("--fast-math", nargs="+", default=["on"], choices=("on", "off"), help="the interaction kernel with CUDA fast math (Physics.fast_math)")
    parser.add_argument("--profile", action="store_true", help="also print the time of each stage of a step")
    parser.add_argument("--kernels", action="store_true", help="also print the device time of each kernel per step (CUDA only)")
    args = parser.parse_args(argv)
    if args.kernels and not wp.get_device(args.device).is_cuda:
        parser.error(f"--kernels times CUDA kernels: give a CUDA device (got {args.device})")
    switch = {"auto": None, "on": True, "off": False}
    for n in args.particles:
        # every combination in one process, so that the kernels they share compile once
        for integrator, masks, fast in itertools.product(args.integrator, args.row_masks, args.fast_math):
            changes = dict(cells_per_support=args.cells_per_support, integrator=integrator, trim_rows=args.trim_rows, row_masks=switch[masks], fast_math=switch[fast])
            print(json.dumps(run_bench(args.device, n, args.hdp, args.steps, **changes)), flush=True)
            if args.kernels:
                print(json.dumps(profile_kernels(args.device, n, args.hdp, **changes)), flush=True)
        if args.profile:
            print(json.dumps(profile_stages(args.device, n, args.hdp)), flush=True)


def profile_kernels(device: str, particles: int, h_over_dp: float = 2.0, steps: int = 10, **physics_changes) -> dict:
    """Device time of each kernel [ms per step] over ``steps`` steps launched one by one (not as
    the captured graph), from Warp's CUDA activity timing (``wp.timing_begin``).

    Returns the kernels by name (Warp's kernel names, the module's hash left out) with their
    time and launches per step, the largest first, and their total.
    """
    import warp as wp

    from sph import Solver

    scene, physics = spheric2_scene(spheric2_dp(particles, h_over_dp), h_over_dp)
    solver = Solver(scene, physics.replace(**physics_changes), device=device)
    solver.run_steps(3)  # compiled, and the leapfrog primed
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    for _ in range(steps):
        solver.step()
    results = wp.timing_end()
    kernels: dict[str, list] = {}
    for r in results:
        name = r.name.removeprefix("forward kernel ").rsplit("_", 1)[0] if "_" in r.name else r.name
        entry = kernels.setdefault(name, [0.0, 0])
        entry[0] += r.elapsed / steps
        entry[1] += 1
    ordered = sorted(kernels.items(), key=lambda kv: -kv[1][0])
    return {"particles": solver.n, "integrator": solver.physics.integrator, "h_over_dp": h_over_dp, "device": device_name(device),
            "kernel_ms_per_step": {k: round(v[0], 4) for k, v in ordered}, "launches_per_step": {k: v[1] / steps for k, v in ordered},
            "total_ms_per_step": sum(v[0] for _, v in ordered)}


def profile_stages(device: str, particles: int, h_over_dp: float = 2.0, steps: int = 20) -> dict:
    """Device time [ms per step] of the stages of a step, each synchronised, over ``steps`` steps.

    Stages: ``sort`` (cells, radix sort, gathers), ``rates`` (EOS, wall state, interaction; two
    per step), and ``rest`` (time step, integrator, loads, checks, clock) as the remainder.
    """
    import time

    import warp as wp

    from sph import Solver

    scene, physics = spheric2_scene(spheric2_dp(particles, h_over_dp), h_over_dp)
    solver = Solver(scene, physics, device=device)
    solver.run_steps(3)
    sort = rates = total = 0.0
    for _ in range(steps):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        solver.cells.sort(solver.pos, solver.kind, solver._sorted, solver.health_count, solver.health_first)
        wp.synchronize_device(device)
        t1 = time.perf_counter()
        solver._evaluate_rates()
        wp.synchronize_device(device)
        t2 = time.perf_counter()
        solver.step()  # the full step (sorts and evaluates again) for the total
        wp.synchronize_device(device)
        t3 = time.perf_counter()
        sort += t1 - t0
        rates += t2 - t1
        total += t3 - t2
    per = 1e3 / steps
    result = {"particles": solver.n, "step_ms": total * per, "sort_ms": sort * per, "rates_ms_per_evaluation": rates * per}
    result["rest_ms"] = result["step_ms"] - result["sort_ms"] - 2.0 * result["rates_ms_per_evaluation"]
    return result


if __name__ == "__main__":
    main()
