"""What a run will cost, known before it starts: particle slots, time steps, wall time, memory.

``pelton simulate`` prints the :class:`Estimate` of a run before it builds the solver and refuses
one past :data:`WALL_LIMIT_S` unless ``--yes`` is given; the computational bounds
(:data:`MAX_WRITE_INSTANTS`, :data:`MAX_STEPS`) refuse a run that no machine could finish, for
every command that prepares a case.

The step count is a floor: the acoustic time step of :mod:`sph.integrator`,
dt <= CFL h / c0 (the force and viscous conditions only shorten it, as does the cut of the last
step before each write instant), gives at least t_end c0 / (CFL h) steps. The wall time is steps x (slots over the engine's throughput measured by
``pelton bench`` (docs/performance.md): :data:`CPU_PARTICLE_STEPS_PER_CORE` per CPU core,
:data:`GPU_PARTICLE_STEPS` on a GPU; plus :data:`STEP_OVERHEAD_S`, the launch cost of a step that
dominates small runs).

>>> steps_floor(t_end=0.03, h=0.017, c0=400.0, cfl=0.2)
3530
>>> Estimate(slots=4252, fluid=2556, boundary=1696, steps=3530, device="cpu", workers=2).wall_s
44.13...
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

CPU_PARTICLE_STEPS_PER_CORE = 2.5e5
"""Particle-steps per second and CPU core [1/s]: the SPHERIC-2 benchmark's 2.8e5 on one core and
4.9e5 on two (106 k particles), and a 2D jet on a plate's 3.2e5 on two (docs/performance.md),
rounded down."""
GPU_PARTICLE_STEPS = 1.0e8
"""Particle-steps per second on a GPU [1/s]: 1.03-1.18e8 on an NVIDIA H100 at 0.4-5 M particles
(docs/performance.md); a smaller GPU is slower, so the wall time of a GPU run is a floor."""
BYTES_PER_SLOT = 170
"""Device memory per particle slot [B] (measured 166-177 B by ``pelton bench``)."""
BYTES_PER_SLOT_MOVING = 36
"""More device memory per slot with a moving body [B]: the reference position (3 float64) and
the wall acceleration (3 float32)."""
BYTES_PER_CELL = 8
"""Device memory per cell of the neighbour grid [B]: the start index of each cell in the wall
and the fluid regions (two 4-byte integers)."""
SERIES_BYTES_PER_BODY = 2048 * 2 * 24
"""Device memory of one body's load series [B]: force and torque (float64 3-vectors) for the
2048 steps that :class:`sph.Solver` buffers between two reads."""
SERIES_BYTES = 2048 * 2 * 8
"""Device memory of the time and time-step series of those steps [B]."""
STEP_OVERHEAD_S = {"cpu": 4e-3, "cuda": 1e-4}
"""Wall time of a step beyond its particle work [s]: some forty kernel launches and the thread
pool's hand-offs on the CPU (5.7 ms a step for 794 slots of the 2D rotating bucket on 2 cores, of
which 1.6 ms is particle work at the rate above); one captured graph on CUDA."""
WALL_LIMIT_S = 3600.0
"""Estimated wall time past which ``pelton simulate`` refuses a run unless ``--yes`` [s]."""
MAX_WRITE_INSTANTS = 1_000_000
"""Most write instants a run may have (t_end / output_every) [-]: each writes a row and is a
synchronisation of the device; a million is far past any case's need."""
MAX_STEPS = 1.0e9
"""Most time steps a run may need [-]: 1e9 steps take years on any device the engine runs on."""


def steps_floor(t_end: float, h: float, c0: float, cfl: float) -> int:
    """The fewest time steps that reach ``t_end`` [s] with smoothing length ``h`` [m], speed of
    sound ``c0`` [m/s] and Courant number ``cfl`` [-] (module docstring); ``MAX_STEPS`` + 1 where
    that overflows."""
    try:
        steps = t_end * c0 / (cfl * h)
    except (OverflowError, ZeroDivisionError):
        steps = math.inf
    return int(min(math.ceil(steps), MAX_STEPS + 1)) if math.isfinite(steps) else int(MAX_STEPS + 1)


def workers(device: str) -> int:
    """CPU cores the engine's neighbour loops share on ``device`` (1 for a GPU) [-]."""
    return 1 if device.startswith("cuda") else max(1, len(os.sched_getaffinity(0)))


@dataclass(frozen=True)
class Estimate:
    """The size and cost of a run before it starts.

    Parameters
    ----------
    slots : int
        Particle slots the solver allocates [-] (:meth:`sph.Solver.slots_for`).
    fluid, boundary : int
        Of them, the fluid and the wall particles at the start [-] (the rest: inlet buffers and
        the free slots that the inlets fill).
    steps : int
        Time steps, at least (:func:`steps_floor`) [-].
    device : str
        Warp device.
    workers : int
        CPU cores sharing the work (1 on a GPU) [-].
    cells : int
        Cells of the neighbour grid over the domain box [-].
    bodies : int
        Wall bodies, each with a device buffer of its force and torque series [-].
    moving : bool
        Whether a body moves (each slot then also holds its reference position and wall
        acceleration).
    """

    slots: int
    fluid: int
    boundary: int
    steps: int
    device: str
    workers: int = 1
    cells: int = 0
    bodies: int = 0
    moving: bool = False

    @property
    def bytes(self) -> int:
        """Device memory the solver allocates [B]: :data:`BYTES_PER_SLOT` per particle slot,
        :data:`BYTES_PER_CELL` per cell of the grid and the series buffers
        (:data:`SERIES_BYTES_PER_BODY` per body and :data:`SERIES_BYTES` besides), with
        :data:`BYTES_PER_SLOT_MOVING` more per slot for moving bodies."""
        per_slot = BYTES_PER_SLOT + (BYTES_PER_SLOT_MOVING if self.moving else 0)
        return int(self.slots * per_slot + self.cells * BYTES_PER_CELL + max(self.bodies, 1) * SERIES_BYTES_PER_BODY + SERIES_BYTES)

    @property
    def throughput(self) -> float:
        """Measured particle-steps per second on this device [1/s]."""
        return GPU_PARTICLE_STEPS if self.device.startswith("cuda") else CPU_PARTICLE_STEPS_PER_CORE * self.workers

    @property
    def wall_s(self) -> float:
        """Estimated stepping wall time [s]: steps x (slots / :attr:`throughput` + the step overhead)."""
        overhead = STEP_OVERHEAD_S["cuda" if self.device.startswith("cuda") else "cpu"]
        return self.steps * (self.slots / self.throughput + overhead)

    def line(self) -> str:
        """One line for the terminal: the counts, the steps and the wall time."""
        where = f"{self.device} ({self.workers} core{'s' if self.workers > 1 else ''})" if not self.device.startswith("cuda") else self.device
        return (f"estimate: {self.slots:,} particle slots ({self.fluid:,} fluid, {self.boundary:,} wall at the start), "
                f"at least {self.steps:,} time steps, about {duration(self.wall_s)} on {where} at {self.throughput:.2g} particle-steps/s")


def estimate(prepared, device: str) -> Estimate:
    """The :class:`Estimate` of a prepared run (:class:`pelton_app.cases.case.Prepared`) on
    ``device``: its exact slot count (:meth:`sph.Solver.slots_for`), its particles, its grid's
    cells and its step floor from its scheme (:func:`steps_floor`); for a refined run
    (:mod:`pelton_app.cases.refinement`) the slots, particles and cells of both levels
    (:func:`sph.vres.plan_levels`) at the fine level's step. Builds the inlet buffers, not the
    solver; needs only the engine (NumPy and Warp).

    Raises
    ------
    ValueError
        For a grid of more cells than an index holds (:meth:`sph.neighbours.CellGrid.covering`).
    """
    from sph import Solver
    from sph.neighbours import CellGrid
    from sph.scheme import Scheme

    scene = prepared.scene
    scheme = Scheme.from_physics(prepared.physics, scene.dim, scene.dp, False, False, scene.mirror)
    scenes = [scene]
    slots = Solver.slots_for(scene, prepared.physics)
    if getattr(prepared, "refinement", None) is not None:  # two levels: the coarse one outside the zone, the fine one in it
        from sph.vres import plan_levels

        levels = plan_levels(prepared.refinement.coarse, scene, prepared.refinement.zone, prepared.physics)
        scenes, slots = [levels.coarse, levels.fine], levels.slots(prepared.physics)
    cells = sum(CellGrid.covering(sc.domain_lo, sc.domain_hi, scheme.cell * sc.dp / scene.dp, sc.dim).n_cells for sc in scenes)
    return Estimate(slots=slots, fluid=int(sum(sc.n_fluid for sc in scenes)), boundary=int(sum(sc.n_boundary for sc in scenes)),
                    steps=steps_floor(prepared.t_end, scheme.h, scheme.c0, scheme.cfl), device=device, workers=workers(device),
                    cells=int(cells), bodies=len(scene.bodies), moving=any(b.motion is not None for b in scene.bodies))


def duration(seconds: float) -> str:
    """A wall time in the unit a person reads it in.

    >>> duration(42.0), duration(5400.0), duration(3e6)
    ('42 s', '90 min', '34.7 d')
    """
    if not math.isfinite(seconds):
        return "forever"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 172800:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 86400:.3g} d"
