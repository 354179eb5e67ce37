"""``pelton bench``: particle-steps per second of the engine on the SPHERIC-2 3D dam break."""

import json
from typing import Annotated

import typer


def bench(
    device: Annotated[str, typer.Option(help="Warp device: cpu or cuda[:n].")] = "cpu",
    particles: Annotated[int, typer.Option(help="Approximate total particle count (fluid + walls).")] = 100_000,
    hdp: Annotated[float, typer.Option("--hdp", help="Smoothing length over particle spacing h/dp.")] = 2.0,
    steps: Annotated[int, typer.Option(help="Timed steps (default 200 on CUDA, 20 on the CPU).")] = 0,
    integrator: Annotated[str, typer.Option(help="Time integrator: symplectic (two force evaluations a step) or leapfrog (one).")] = "symplectic",
    json_: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
):
    """Time the engine on the SPHERIC benchmark 2 dam break (Kleefsman et al. 2005).

    Reports all particles x steps / wall seconds, the particle force evaluations per second
    (two per symplectic step, one per leapfrog step) and the device memory per particle.
    """
    if particles < 1000:
        typer.echo(f"error: --particles must be at least 1000 (got {particles})", err=True)
        raise typer.Exit(2)
    if not 1.0 <= hdp <= 4.0:
        typer.echo(f"error: --hdp must lie in [1, 4] (got {hdp})", err=True)
        raise typer.Exit(2)
    if integrator not in ("symplectic", "leapfrog"):
        typer.echo(f"error: --integrator must be symplectic or leapfrog (got {integrator!r})", err=True)
        raise typer.Exit(2)
    if steps < 0:
        typer.echo(f"error: --steps must be >= 0 (got {steps})", err=True)
        raise typer.Exit(2)
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    try:
        wp.get_device(device)
    except (ValueError, RuntimeError) as exc:
        typer.echo(f"error: unknown device {device!r} ({exc})", err=True)
        raise typer.Exit(2)
    from pelton_app.bench import run_bench

    result = run_bench(device, particles, hdp, steps or None, integrator=integrator)
    if json_:
        typer.echo(json.dumps(result))
        return
    typer.echo(
        f"{result['case']} on {result['device']}: {result['particles']:,} particles, {result['steps']} steps in "
        f"{result['wall_s']:.2f} s\n  {result['particle_steps_per_s']:.3e} particle-steps/s, "
        f"{result['force_evaluations_per_s']:.3e} force evaluations/s, {result['bytes_per_particle']:.0f} B/particle\n"
        f"  {result['ratio_to_reference']:.2f} x {result['reference_particle_steps_per_s']:.3g} particle-steps/s of {result['reference']}"
    )
