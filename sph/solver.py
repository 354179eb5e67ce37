"""The SPH solver: assembles what a scene needs and advances it in time.

>>> import numpy as np
>>> from sph import Physics, Scene, Solver
>>> scene = Scene(dim=2, dp=0.1, domain_lo=(-1, -1), domain_hi=(1, 1))
>>> scene.add_fluid(np.array([[0.0, 0.0], [0.1, 0.0]]))
>>> solver = Solver(scene, Physics(c0=10.0, gravity=(0.0, 0.0, 0.0)), device="cpu")
>>> solver.run(1e-3)
>>> solver.time
0.001
"""

from __future__ import annotations

import os
import sys
import time as _time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import warp as wp

from sph.bodies import MotionTables, accumulate_body_loads, body_kinematics, record_body_loads
from sph.corrections import make_kernel_correction_kernel
from sph.health import N_CODES, diagnose, interior_flags, make_health_kernel, make_penetration_allowance_kernel, make_penetration_kernel
from sph.interpolation import PointValues, grid_of, make_interpolation_kernel
from sph.integrator import REDUCE_CHUNK, advance_clock, make_leapfrog_kernels, make_symplectic_kernels, make_time_step_kernel, reduce_rates
from sph.inlets import FreeSlots, InletTables, advance_inlets, apply_outlets, inlet_buffer, spawn_from_inlets
from sph.interaction import make_eos_kernel, make_interaction_kernel, make_shepard_kernel
from sph.mirror import make_reflection_kernel, whole_body_loads
from sph.kinds import FLUID, REMOVED, inlet_kind
from sph.neighbour_loop import narrow_positions
from sph.neighbours import CellGrid, CellList
from sph.results import BodyLoads, Fields
from sph.scene import Scene, SceneError
from sph.scheme import Scheme
from sph.settings import Physics
from sph.shifting import make_shifting_kernels
from sph.turbulence import make_sps_stress_kernel
from sph.walls import make_adami_wall_kernel, wall_curvature

_INT_MAX = 2**31 - 1
_EXTRA = "extra:"
"""Prefix of the caller's arrays in a checkpoint file (:meth:`Solver.save_checkpoint`)."""


def _slot_plan(scene: Scene, support: float):
    """The particle slots of a scene whose kernel support is ``support`` [m].

    An inlet's buffer covers the support: ``ceil(support / dp) + 1`` layers unless the inlet
    names its own. Each of its cross-section's sites creates a fluid particle every dp / V of
    flow, so ``ceil(V_max duration / dp) + 2`` slots per site are reserved for it, V_max the
    profile's largest speed.

    Returns
    -------
    (int, list, int, int)
        Buffer layers of an inlet that names none, the buffers (:func:`sph.inlets.inlet_buffer`
        of each inlet), the initial live particles (fluid, boundary, buffers) and all slots.
    """
    layers = int(np.ceil(support / scene.dp)) + 1
    buffers = [inlet_buffer(inlet, scene.dim, scene.dp, inlet.layers or layers, scene.mirror) for inlet, _ in scene.inlets]
    n_initial = scene.n_fluid + scene.n_boundary + sum(len(b[0]) for b in buffers)
    reserve = 0
    for (inlet, duration), (pos, _, _) in zip(scene.inlets, buffers):
        sites = len(pos) // (inlet.layers or layers)
        reserve += sites * (int(np.ceil(max(inlet.profile.v) * duration / scene.dp)) + 2)
    return layers, buffers, n_initial, n_initial + reserve


def advance_while(stepper, flag) -> None:
    """Call ``stepper.step()`` while the device flag ``flag`` (int array of one) is set: on
    CUDA as one captured graph with a device-side while condition (``stepper._graph``, captured
    on the first call after one step that loads every module), so no step waits on the host;
    on the CPU a loop that reads the flag (host memory) and also ends at
    ``stepper.stop_requested``. One loop for a :class:`Solver` and for two coupled ones
    (:class:`sph.vres.RefinedSolver`)."""
    if stepper.device.is_cuda:
        if stepper._graph is None:
            stepper.step()
            wp.synchronize_stream(wp.get_stream(stepper.device))  # this run's stream only: others may be stepping
            if flag.numpy()[0] == 0:
                return
            with wp.ScopedCapture(stepper.device) as capture:
                wp.capture_while(flag, stepper.step)
            stepper._graph = capture.graph
        wp.capture_launch(stepper._graph)
    else:
        while flag.numpy()[0] and not stepper.stop_requested:
            stepper.step()



def write_checkpoint(path, state: dict, extra: dict | None = None) -> None:
    """Write a solver's ``state`` (name -> array) and the caller's ``extra`` arrays to ``path``
    (.npz), through a temporary file renamed into place, so an interruption never leaves a
    broken checkpoint."""
    data = dict(state)
    data.update({f"{_EXTRA}{name}": np.asarray(value) for name, value in (extra or {}).items()})
    path = os.fspath(path)
    tmp = path + ".tmp.npz"
    np.savez_compressed(tmp, **data)
    os.replace(tmp, path)


def read_checkpoint(path):
    """The (state, extra) dicts of a checkpoint written by :func:`write_checkpoint`; a file that
    cannot be read (damaged, truncated) is a :class:`SceneError` naming it."""
    path = os.fspath(path)
    try:
        with np.load(path) as data:
            stored = {name: data[name] for name in data.files}
    except Exception as exc:  # zipfile, zlib, pickle and OS errors alike: the file is unusable
        raise SceneError(f"checkpoint {path} cannot be read ({type(exc).__name__}: {exc})") from None
    extra = {name[len(_EXTRA):]: value for name, value in stored.items() if name.startswith(_EXTRA)}
    return {name: value for name, value in stored.items() if not name.startswith(_EXTRA)}, extra

class Solver:
    """Weakly-compressible SPH solver for one :class:`~sph.scene.Scene`.

    Parameters
    ----------
    scene : Scene
        Particles, bodies and domain.
    physics : Physics
        Scheme settings.
    device : str
        Warp device, "cpu" or "cuda[:n]".
    series_capacity : int
        Steps buffered on the device between two reads of the time series.
    cpu_threads : int or None
        Threads that share the neighbour loops on the CPU (None: one per available core).
    spare_slots : int
        Free particle slots beyond the scene's and its inlets' (for fluid another part of the
        program creates: :mod:`sph.vres`).

    Notes
    -----
    Only what the scene needs is allocated and compiled: wall-state kernels only with Adami
    walls, kinematics only with moving bodies, load accumulation only for tracked bodies, XSPH and
    Shepard arrays only when switched on. Kernels are cached per :class:`~sph.scheme.Scheme`, so a
    second solver with the same scheme in the same process starts without compiling. On CUDA
    the step loop runs as one captured graph with a device-side while condition: the host waits
    only at output times.
    """

    def __init__(self, scene: Scene, physics: Physics, device: str = "cpu", series_capacity: int = 2048, cpu_threads: int | None = None, spare_slots: int = 0):
        if scene.n_fluid + scene.n_boundary == 0 and not scene.inlets:
            raise SceneError("the scene has no particles and no inlet")
        self.scene = scene
        self.physics = physics
        self.device = wp.get_device(device)
        moving = any(b.motion is not None for b in scene.bodies)
        tracked = any(b.track_force for b in scene.bodies)
        self.scheme = s = Scheme.from_physics(physics, scene.dim, scene.dp, moving, tracked, scene.mirror, cuda=self.device.is_cuda)
        self.n_boundary = scene.n_boundary  # after each sort the boundary particles occupy [0, n_boundary)
        # particle slots: live particles, then free ones
        self.inlet_layers, self._buffers, self.n_initial, self.n = _slot_plan(scene, s.support)
        self.n += int(spare_slots)
        self.n_bodies = len(scene.bodies)
        self.series_capacity = series_capacity
        self._build_arrays()
        self.grid = CellGrid.covering(scene.domain_lo, scene.domain_hi, s.cell, scene.dim)
        # the symplectic step's start-of-step positions hold nothing while the step sorts: the
        # sort gathers through them (24 B a slot saved)
        self.cells = CellList(self.grid, self.n, self.device, scratch=None if s.leapfrog else self.pos_n)
        self._neighbour_arg_list = None
        self.cpu_threads = 1 if self.device.is_cuda else max(1, cpu_threads or len(os.sched_getaffinity(0)))
        self._pool = ThreadPoolExecutor(self.cpu_threads) if self.cpu_threads > 1 else None
        self._kernels()
        self._graph = None
        self.stop_requested = False
        self._primed = False  # leapfrog: the rates of the current state are known
        self._cells_sorted = False  # the particles have been sorted by cell once
        self._series_t, self._series_dt, self._series_f, self._series_m = [], [], [], []
        self.wall_s = 0.0
        self._target = self._since = 0.0  # the end time of the steps launched by start(), and when the wall clock last counted
        if moving:
            self._launch(body_kinematics, [self.t, self.dt, wp.float64(0.0), self.kind, self.ref_pos, self.body_moving, *self._motion_args(), self.pos, self.vel, self.wall_acc, *self._normal_motion_args()])
        self._move_inlets(0.0, 0.0)

    @staticmethod
    def slots_for(scene: Scene, physics: Physics) -> int:
        """Particle slots that ``Solver(scene, physics)`` allocates, by the solver's own rule: the
        scene's fluid and boundary particles, every inlet's buffer and the slots reserved for
        the fluid it creates over its duration. Builds the inlet buffers, not the solver."""
        support = Scheme.from_physics(physics, scene.dim, scene.dp, False, False, scene.mirror).support
        return _slot_plan(scene, support)[3]

    # ------------------------------------------------------------------ set-up
    def _build_arrays(self):
        sc, s, dev = self.scene, self.scheme, self.device
        bodies = sc.bodies
        free = self.n - self.n_initial
        buffers = self._buffers
        pos = np.concatenate([sc.fluid_positions] + [b.positions for b in bodies] + [b[0] for b in buffers] + [np.zeros((free, 3))])
        vel = np.zeros_like(pos)
        vel[: sc.n_fluid] = sc.fluid_velocities
        vol = np.concatenate([sc.fluid_volumes] + [b.volumes for b in bodies] + [np.full(len(b[0]), b[2]) for b in buffers] + [np.zeros(free)])
        kind = np.concatenate(
            [np.full(sc.n_fluid, int(FLUID))]
            + [np.full(len(b.positions), k) for k, b in enumerate(bodies)]
            + [np.full(len(b[0]), inlet_kind(k)) for k, b in enumerate(buffers)]
            + [np.full(free, int(REMOVED))]
        ).astype(np.int32)
        rho = np.full(self.n, s.rho0)
        rho[: sc.n_fluid] = np.where(np.isnan(sc.fluid_densities), s.rho0, sc.fluid_densities)
        pid = np.concatenate([np.arange(self.n_initial), np.full(free, -1)]).astype(np.int32)
        f32, v3 = wp.float32, wp.vec3
        self.pos = wp.array(pos, dtype=wp.vec3d, device=dev)
        self.pos_loop = wp.zeros(self.n, dtype=v3, device=dev)  # float32 copy for the neighbour loops
        self.vel = wp.array(vel, dtype=v3, device=dev)
        self.rho = wp.array(rho, dtype=f32, device=dev)
        self.mass = wp.array(rho * vol, dtype=f32, device=dev)
        self.kind = wp.array(kind, dtype=int, device=dev)
        self.pid = wp.array(pid, dtype=int, device=dev)
        self.press = wp.zeros(self.n, dtype=f32, device=dev)
        self.drho = wp.zeros(self.n, dtype=f32, device=dev)
        self.acc = wp.zeros(self.n, dtype=v3, device=dev)
        self.visc_rate = wp.zeros(self.n, dtype=f32, device=dev)
        if s.leapfrog:  # the half-step state, across the sort of the step
            self.vel_half = wp.zeros(self.n, dtype=v3, device=dev)
            self.rho_half = wp.zeros(self.n, dtype=f32, device=dev)
        else:  # the symplectic scheme's state at the start of the step
            self.pos_n = wp.zeros(self.n, dtype=wp.vec3d, device=dev)
            self.vel_n = wp.zeros(self.n, dtype=v3, device=dev)
            self.rho_n = wp.zeros(self.n, dtype=f32, device=dev)
        dummy_v3 = self._no_vec3 = wp.zeros(1, dtype=v3, device=dev)
        self.xsph = wp.zeros(self.n, dtype=v3, device=dev) if s.xsph > 0 else dummy_v3
        self.volume = wp.array(vol, dtype=f32, device=dev) if s.walls == "adami" else wp.zeros(1, dtype=f32, device=dev)
        self.rho_filtered = wp.zeros(self.n, dtype=f32, device=dev) if s.shepard_every > 0 else None
        dummy_m33 = wp.zeros(1, dtype=wp.mat33, device=dev)
        self.correction = wp.zeros(self.n, dtype=wp.mat33, device=dev) if s.kernel_correction else dummy_m33
        self.sps_stress = wp.zeros(self.n, dtype=wp.mat33, device=dev) if s.sps else dummy_m33
        if s.shifting:  # the surface indicator, inverse moment matrix and raw shift, then displacement
            self.shift_lambda = wp.zeros(self.n, dtype=f32, device=dev)
            self.shift_moment_inv = wp.zeros(self.n, dtype=wp.mat33, device=dev)
            self.shift_sum = wp.zeros(self.n, dtype=v3, device=dev)
        # the free-surface marks of the tensile instability control, set by each shifting pass;
        # until the first one every particle counts as on the surface (the symmetric form)
        self.near_surface = wp.ones(self.n, dtype=int, device=dev) if s.tensile_control else wp.zeros(1, dtype=int, device=dev)
        # the walls' normals into the fluid, for the Riemann problem posed along them and the
        # smooth walls' terms
        if s.wall_normals:
            normals = np.zeros((self.n, 3))
            if bodies:
                normals[sc.n_fluid : sc.n_fluid + sc.n_boundary] = np.concatenate([b.normals for b in bodies])
            self.wall_normal = wp.array(normals, dtype=v3, device=dev)
            if s.moving_bodies:
                self.ref_normal = wp.array(normals, dtype=v3, device=dev)
        else:
            self.wall_normal = dummy_v3
        # the walls' curvature tensors (the Adami pressure's centripetal term), fixed with the bodies
        if s.wall_curvature:
            diagonal, off_diagonal = np.zeros((self.n, 3)), np.zeros((self.n, 3))
            first = sc.n_fluid
            for b in bodies:
                d, o = wall_curvature(b.positions, b.normals, s.support, 1.0 / s.support)
                diagonal[first : first + len(d)], off_diagonal[first : first + len(d)] = d, o
                first += len(d)
            self.curvature_diagonal = wp.array(diagonal, dtype=v3, device=dev)
            self.curvature_off_diagonal = wp.array(off_diagonal, dtype=v3, device=dev)
            if s.moving_bodies:  # estimated in place once, then turned with the bodies
                self.ref_curvature_diagonal = wp.array(diagonal, dtype=v3, device=dev)
                self.ref_curvature_off_diagonal = wp.array(off_diagonal, dtype=v3, device=dev)
                self.body_spin = wp.zeros(len(bodies), dtype=v3, device=dev)  # each body's angular velocity, set with its motion
        else:
            self.curvature_diagonal = self.curvature_off_diagonal = dummy_v3
        if not (s.wall_curvature and s.moving_bodies):
            self.body_spin = dummy_v3
        # the arrays that follow the particles when they are sorted
        self._sorted = [self.vel, self.rho, self.mass, self.pid]
        if s.leapfrog:
            self._sorted += [self.vel_half, self.rho_half]
        if s.walls == "adami":
            self._sorted.append(self.volume)
        if s.tensile_control:
            self._sorted.append(self.near_surface)
        if s.wall_normals:
            self._sorted.append(self.wall_normal)
            if s.moving_bodies:
                self._sorted.append(self.ref_normal)
        if s.wall_curvature:
            self._sorted += [self.curvature_diagonal, self.curvature_off_diagonal]
            if s.moving_bodies:
                self._sorted += [self.ref_curvature_diagonal, self.ref_curvature_off_diagonal]
        if s.moving_bodies:
            self.ref_pos = wp.array(pos, dtype=wp.vec3d, device=dev)
            self.wall_acc = wp.zeros(self.n, dtype=v3, device=dev)
            self._sorted += [self.ref_pos, self.wall_acc]
            self.motion = MotionTables(bodies, dev)
        else:
            self.wall_acc = dummy_v3
        self.body_moving = wp.array([int(b.motion is not None) for b in bodies] or [0], dtype=int, device=dev)
        wall_pos = np.concatenate([b.positions for b in bodies]) if bodies else np.zeros((0, 3))
        self.wall_interior = wp.array(interior_flags(wall_pos, sc.dp, sc.dim) if bodies else np.zeros(1, np.int32), dtype=int, device=dev)
        if sc.inlets:
            self.inlet_tables = InletTables([i for i, _ in sc.inlets], [s.rho0 * b[2] for b in buffers], [i.layers or self.inlet_layers for i, _ in sc.inlets], sc.dp, dev)
        self.spawned = None
        self._free_slots = None
        if sc.inlets or self.n > self.n_initial:  # fluid created in the free slots: their count this step, the next particle id
            self.spawned = wp.zeros(1, dtype=int, device=dev)
            self.next_pid = wp.array([self.n_initial], dtype=int, device=dev)
        if sc.outlets:
            self.outlet_points = wp.array(np.array([o[0] for o in sc.outlets]), dtype=wp.vec3d, device=dev)
            self.outlet_normals = wp.array(np.array([o[1] for o in sc.outlets]), dtype=wp.vec3d, device=dev)
        self.body_tracked = wp.array([int(b.track_force) for b in bodies] or [0], dtype=int, device=dev)
        nb = max(self.n_bodies, 1)
        self.axis_point = wp.array(np.array([b.axis_point for b in bodies] or [(0.0, 0.0, 0.0)], float), dtype=wp.vec3d, device=dev)
        self.force = wp.zeros(nb, dtype=wp.vec3d, device=dev)
        self.torque = wp.zeros(nb, dtype=wp.vec3d, device=dev)
        cap = self.series_capacity
        self.series_force = wp.zeros((cap, nb), dtype=wp.vec3d, device=dev)
        self.series_torque = wp.zeros((cap, nb), dtype=wp.vec3d, device=dev)
        self.series_t = wp.zeros(cap, dtype=wp.float64, device=dev)
        self.series_dt = wp.zeros(cap, dtype=wp.float64, device=dev)
        self.n_recorded = wp.zeros(1, dtype=int, device=dev)
        # clock and control scalars
        self.t = wp.zeros(1, dtype=wp.float64, device=dev)
        self.dt = wp.zeros(1, dtype=wp.float64, device=dev)
        self.dt_stable = wp.zeros(1, dtype=wp.float64, device=dev)
        self.t_stop = wp.zeros(1, dtype=wp.float64, device=dev)
        self.step_count = wp.zeros(1, dtype=int, device=dev)
        self.step_stop = wp.array([_INT_MAX], dtype=int, device=dev)
        self.keep_going = wp.ones(1, dtype=int, device=dev)
        self.rates = wp.zeros(2, dtype=f32, device=dev)
        self.n_clamped = wp.zeros(1, dtype=int, device=dev)
        self.health_count = wp.zeros(N_CODES, dtype=int, device=dev)
        self.health_first = wp.array(np.full(N_CODES, _INT_MAX, np.int32), dtype=int, device=dev)
        self.penetration_count = wp.zeros(1, dtype=int, device=dev)
        self.excluded = wp.zeros(1, dtype=int, device=dev)

    def _kernels(self):
        s = self.scheme
        self.k_eos = make_eos_kernel(s)
        self.k_interaction = make_interaction_kernel(s)
        self.k_wall = make_adami_wall_kernel(s) if s.walls == "adami" else None
        self.k_time_step = make_time_step_kernel(s)
        if s.leapfrog:
            self.k_kick_drift, self.k_kick = make_leapfrog_kernels(s)
        else:
            self.k_predictor, self.k_corrector = make_symplectic_kernels(s)
        self.k_health = make_health_kernel(s)
        self.k_penetration = make_penetration_kernel(s) if self.scene.bodies else None
        self.k_allowance = make_penetration_allowance_kernel(s) if self.scene.bodies and s.penetration_allowance > 0 else None
        self.k_shepard = make_shepard_kernel(s) if s.shepard_every > 0 else None
        self.k_correction = make_kernel_correction_kernel(s) if s.kernel_correction else None
        self.k_sps = make_sps_stress_kernel(s) if s.sps else None
        self.k_shifting = make_shifting_kernels(s) if s.shifting else None
        self.k_reflect = make_reflection_kernel(*self.scene.mirror, s.leapfrog) if self.scene.mirror is not None else None
        self._load_modules()

    def _load_modules(self) -> None:
        """Compile and load this solver's scheme kernels (its ``k_*``, each a module of its own)
        up front and side by side, one thread per core; on CUDA the engine's modules too. Warp
        otherwise compiles each module at its first launch, one after the other: on a GPU
        machine, whose kernel cache starts empty, the first step waited for some forty
        compilations, and on the CPU the kernels that several threads launch at once must be
        loaded before. A module already loaded on the device costs nothing. The CPU leaves the
        engine's other modules to their first launch: a cold cache (CI) would compile kernels a
        scene never runs."""
        modules = []
        for name, value in vars(self).items():
            for kernel in (value if isinstance(value, tuple) else (value,)) if name.startswith("k_") else ():
                if isinstance(kernel, wp.Kernel) and kernel.module not in modules:
                    modules.append(kernel.module)
        workers = self.cpu_threads if self.device.is_cpu else max(1, len(os.sched_getaffinity(0)))
        wp.force_load(device=self.device, modules=modules, max_workers=workers)
        if self.device.is_cuda:
            wp.load_module(sys.modules["sph"], device=self.device, recursive=True, max_workers=workers)

    def _launch(self, kernel, args, dim=None):
        wp.launch(kernel, self.n if dim is None else dim, inputs=args, device=self.device)

    def _launch_neighbour_loop(self, kernel, args, lo: int, hi: int):
        """Launch a kernel that loops over neighbours on the sorted particles [lo, hi) (its last
        argument is the index offset).

        Warp runs a CPU launch on one thread and releases the GIL while it runs, so on the CPU the
        range is split across a pool of Python threads, one per core."""
        if hi <= lo:
            return
        if self._pool is None:
            wp.launch(kernel, hi - lo, inputs=[*args, lo], device=self.device)
            return
        bounds = np.linspace(lo, hi, self.cpu_threads + 1).astype(int)
        jobs = [self._pool.submit(wp.launch, kernel, int(hi - lo), inputs=[*args, int(lo)], device=self.device) for lo, hi in zip(bounds[:-1], bounds[1:]) if hi > lo]
        for job in jobs:
            job.result()

    def _motion_args(self):
        m = self.motion
        return [m.times, m.values, m.cumulative, m.start, m.count, m.centre, m.axis]

    def _normal_motion_args(self):
        """The wall normals that turn with moving bodies (the Riemann and smooth walls) and the
        curvature tensors with the bodies' spin (the curved walls' load), or none."""
        turn = self.scheme.wall_normals and self.scheme.moving_bodies
        args = [int(turn), self.ref_normal if turn else self._no_vec3, self.wall_normal if turn else self._no_vec3]
        if self.scheme.wall_curvature and self.scheme.moving_bodies:  # and their curvature, with their spin
            return args + [1, self.ref_curvature_diagonal, self.ref_curvature_off_diagonal, self.curvature_diagonal, self.curvature_off_diagonal, self.body_spin]
        return args + [0, *[self._no_vec3] * 5]

    # ------------------------------------------------------------------ the algorithm
    def _neighbour_args(self):
        """The cell list's arrays and the grid (dims, float32 corner, inverse cell edge) that
        every neighbour loop takes, built once: the grid is fixed for the run."""
        if self._neighbour_arg_list is None:
            g = self.grid
            self._neighbour_arg_list = [self.cells.keys, self.cells.cell_start, *g.dims, wp.vec3(*g.lo), 1.0 / g.cell]
        return self._neighbour_arg_list

    def _loop_positions(self):
        """The float32 positions the neighbour loops read (:mod:`sph.neighbour_loop`), from the
        integrator's float64 ones: made before each group of loops, after the positions last moved."""
        self._launch(narrow_positions, [self.pos, self.pos_loop])

    def _evaluate_rates(self):
        """Pressure (EOS), wall state, the optional pre-passes (kernel correction, SPS stress)
        and the interaction sums: drho/dt and dv/dt."""
        self._loop_positions()
        self._launch(self.k_eos, [self.rho, self.kind, self.press])
        if self.k_wall is not None:
            self._launch_neighbour_loop(self.k_wall, [self.pos_loop, self.rho, self.press, self.mass, self.volume, self.wall_acc, self.kind, self.vel, self.wall_normal, self.curvature_diagonal,
                                                      self.curvature_off_diagonal, self.body_spin, *self._neighbour_args()], 0, self.n_boundary)
        if self.k_correction is not None:
            self._launch_neighbour_loop(self.k_correction, [self.pos_loop, self.vel, self.rho, self.mass, self.kind, *self._neighbour_args(), self.correction], self.n_boundary, self.n)
        if self.k_sps is not None:
            self._launch_neighbour_loop(self.k_sps, [self.pos_loop, self.vel, self.rho, self.mass, self.kind, *self._neighbour_args(), self.sps_stress], self.n_boundary, self.n)
        args = [self.pos_loop, self.vel, self.rho, self.press, self.mass, self.kind, *self._neighbour_args(), self.body_tracked, self.drho, self.acc, self.visc_rate, self.xsph, self.correction, self.sps_stress,
                self.near_surface, self.wall_normal, self.curvature_diagonal, self.curvature_off_diagonal]
        self._launch_neighbour_loop(self.k_interaction, args, self.n_boundary, self.n)
        if self.scheme.walls == "dbc" or self.scheme.tracked_bodies:
            self._launch_neighbour_loop(self.k_interaction, args, 0, self.n_boundary)

    def _move_bodies(self, fraction: float):
        if self.scheme.moving_bodies:
            self._launch(body_kinematics, [self.t, self.dt, wp.float64(fraction), self.kind, self.ref_pos, self.body_moving, *self._motion_args(), self.pos, self.vel, self.wall_acc, *self._normal_motion_args()])

    def _move_inlets(self, time_fraction: float, step_fraction: float):
        """Buffer particles advance by step_fraction dt with their speed at t + time_fraction dt."""
        if self.scene.inlets:
            self._launch(advance_inlets, [self.t, self.dt, wp.float64(time_fraction), wp.float64(step_fraction), self.kind, self.pos, self.vel, *self.inlet_tables.motion_args()])

    def _exchange_particles(self):
        """Outlets remove fluid beyond their planes; inlets turn buffer particles past their
        planes into fluid in the free slots behind the live particles. The count of slots
        taken this step starts here, for the inlets and for whatever else makes fluid after
        them in the step (:mod:`sph.vres`)."""
        if self.scene.outlets:
            self._launch(apply_outlets, [self.kind, self.pos, self.outlet_points, self.outlet_normals, len(self.scene.outlets), self.cells.removed])
        if self.spawned is not None:
            self.spawned.zero_()
        if self.scene.inlets:
            self._launch(spawn_from_inlets, [self.free_slots(), self.scheme.rho0, *self.inlet_tables.spawn_args()])

    def free_slots(self) -> FreeSlots:
        """Where this solver's new fluid goes (:class:`sph.inlets.FreeSlots`; a solver that
        makes fluid: one with inlets or spare slots)."""
        if self._free_slots is None:
            f = FreeSlots()
            f.kind, f.pos, f.vel, f.rho, f.mass, f.pid = self.kind, self.pos, self.vel, self.rho, self.mass, self.pid
            f.cell_start, f.n_keys, f.capacity = self.cells.cell_start, 2 * self.grid.n_cells, self.n
            f.spawned, f.next_pid, f.health_count = self.spawned, self.next_pid, self.health_count
            self._free_slots = f
        return self._free_slots

    def _body_loads(self):
        if self.scheme.tracked_bodies:
            self.force.zero_()
            self.torque.zero_()
            self._launch(accumulate_body_loads, [self.pos, self.acc, self.mass, self.kind, self.body_tracked, self.axis_point, self.force, self.torque])
            self._launch(record_body_loads, [self.force, self.torque, self.n_recorded, self.series_capacity, self.series_force, self.series_torque], dim=self.n_bodies)

    def _time_step(self):
        """dt from the largest acceleration and viscous rate of the last rate evaluation."""
        self.rates.zero_()
        self._launch(reduce_rates, [self.acc, self.visc_rate, self.kind, self.n, self.rates], dim=(self.n + REDUCE_CHUNK - 1) // REDUCE_CHUNK)
        self._launch(self.k_time_step, [self.rates, self.t, self.t_stop, self.dt, self.dt_stable, self.n_clamped, self.health_count], dim=1)

    def _sort(self):
        self._cells_sorted = True
        self.cells.sort(self.pos, self.kind, self._sorted, self.health_count, self.health_first)

    def _reflect(self):
        """Fluid that crossed the symmetry plane back into the domain (with the leapfrog's
        half-step velocity)."""
        if self.k_reflect is not None:
            half = self.vel_half if self.scheme.leapfrog else self._no_vec3
            self._launch(self.k_reflect, [self.kind, self.pos, self.vel, half])

    def step(self):
        """One time step of the scheme's integrator, the particle shifting, then the bookkeeping
        every step shares."""
        if self.scheme.leapfrog:
            self._leapfrog_step()
        else:
            self._symplectic_step()
        self._shift()
        self._close_step()

    def _shift(self):
        """Particle shifting (:mod:`sph.shifting`): the surface indicator and the raw shift,
        the displacements, then the move, once all are known, so no particle reads a neighbour's
        shifted position."""
        if self.k_shifting is None:
            return
        sums, displacement, move = self.k_shifting
        self._loop_positions()
        fields = [self.pos_loop, self.rho, self.mass, self.kind, *self._neighbour_args(), self.shift_lambda, self.shift_moment_inv, self.shift_sum]
        self._launch_neighbour_loop(sums, fields, self.n_boundary, self.n)
        self._launch_neighbour_loop(displacement, [*fields, self.near_surface], self.n_boundary, self.n)
        self._launch(move, [self.kind, self.shift_sum, self.pos])

    def _symplectic_step(self):
        """Sort by cell, rates at n, dt, then the update (:meth:`_symplectic_update`)."""
        self._sort()
        self._evaluate_rates()
        self._time_step()
        self._symplectic_update()

    def _symplectic_update(self):
        """Predictor, rates at n+1/2, corrector (and reflection at a symmetry plane), body loads:
        the symplectic step once its dt is set (:mod:`sph.vres` sets one dt for two solvers in
        between)."""
        state = [self.kind, self.pos, self.vel, self.rho, self.acc, self.drho, self.xsph, self.pos_n, self.vel_n, self.rho_n]
        self._launch(self.k_predictor, [self.dt, self.step_count, *state])
        self._move_bodies(0.5)
        self._move_inlets(0.5, 0.5)
        self._evaluate_rates()
        self._launch(self.k_corrector, [self.dt, self.step_count, *state])
        self._reflect()
        self._move_bodies(1.0)
        self._move_inlets(1.0, 0.5)
        self._body_loads()

    def _leapfrog_step(self):
        """dt from the rates at n, kick and drift, bodies and inlets to n+1 (and reflection at a
        symmetry plane), sort by cell, rates at n+1, kick, body loads."""
        self._time_step()
        self._launch(self.k_kick_drift, [self.dt, self.step_count, self.kind, self.pos, self.vel, self.rho, self.acc, self.drho, self.xsph, self.vel_half, self.rho_half])
        self._reflect()
        self._move_bodies(1.0)
        self._move_inlets(0.5, 1.0)
        self._sort()
        self._evaluate_rates()
        self._launch(self.k_kick, [self.dt, self.step_count, self.kind, self.vel, self.rho, self.acc, self.drho, self.vel_half, self.rho_half])
        self._body_loads()

    def _prime(self):
        """Leapfrog: the rates of the current state, which the first kick needs."""
        if self.scheme.leapfrog and not self._primed:
            self._sort()
            self._evaluate_rates()
            self._primed = True

    def _close_step(self):
        """Outlets and inlets, density filter, health checks, clock."""
        self._exchange_particles()
        if self.k_shepard is not None or self.k_penetration is not None:
            self._loop_positions()
        if self.k_shepard is not None:
            self._launch(self.k_shepard[0], [self.step_count, self.pos_loop, self.rho, self.mass, self.kind, *self._neighbour_args(), self.rho_filtered, 0])
            self._launch(self.k_shepard[1], [self.step_count, self.rho_filtered, self.rho])
        self._launch(self.k_health, [self.step_count, self.kind, self.vel, self.rho, self.health_count, self.health_first, self.excluded])
        if self.k_penetration is not None:
            args = [self.step_count, self.pos_loop, self.kind, self.pid, self.wall_interior, self.scene.n_fluid, *self._neighbour_args(), self.health_count, self.health_first]
            self._launch_neighbour_loop(self.k_penetration, args, self.n_boundary, self.n)
        if self.k_allowance is not None:
            self._launch(self.k_allowance, [self.health_count, self.health_first, self.penetration_count], dim=1)
        self._launch(
            advance_clock,
            [self.dt, self.t, self.t_stop, self.step_count, self.step_stop, self.n_recorded, self.series_capacity, self.series_t, self.series_dt, self.health_count, N_CODES, self.keep_going],
            dim=1,
        )

    # ------------------------------------------------------------------ running
    def _advance(self):
        """Step until t_stop, a full series buffer or a health stop, without host waits on CUDA."""
        self._prime()
        advance_while(self, self.keep_going)

    def _drain(self):
        """Read the series buffer and the health counters (the only host synchronisation)."""
        k = int(self.n_recorded.numpy()[0])
        if k:
            self._series_t.append(self.series_t.numpy()[:k].copy())
            self._series_dt.append(self.series_dt.numpy()[:k].copy())
            if self.scheme.tracked_bodies:
                self._series_f.append(self.series_force.numpy()[:k].copy())
                self._series_m.append(self.series_torque.numpy()[:k].copy())
            self.n_recorded.zero_()
        counts = self.health_count.numpy()
        if counts[1:].any():
            error = diagnose(counts, self.health_first.numpy(), self.time, self.steps, self.pid.numpy(), self.pos.numpy(), self.rho.numpy(), float(self.dt_stable.numpy()[0]), self.scheme.dt_min, self.scheme.rho0)
            raise error

    def run(self, t_end: float, output_every: float | None = None, on_output=None) -> None:
        """Advance to ``t_end`` [s]; call ``on_output(solver)`` every ``output_every`` [s] of
        simulated time (and at the end). Raises :class:`~sph.health.HealthError` when a health
        check fires; what was output before stays valid. Returns early, between two steps, after
        :meth:`request_stop`."""
        if not np.isfinite(t_end) or t_end < self.time:
            raise ValueError(f"t_end = {t_end} s lies before the current time {self.time} s")
        targets = [t_end] if not output_every else list(np.arange(self.time + output_every, t_end, output_every)) + [t_end]
        for target in targets:
            self.start(target)
            while not self.finish():
                pass
            if self.stop_requested:
                return
            if on_output is not None:
                on_output(self)

    def start(self, t_end: float) -> None:
        """Start advancing to ``t_end`` [s] and return without waiting for the device.

        On CUDA the captured step loop is enqueued on the device's current stream, up to
        ``t_end``, a full series buffer or a health stop, whichever comes first; on the CPU those
        steps run before this returns. Call :meth:`finish` once that work has ended (at once, or
        when the stream is idle), and again while it returns False: so several solvers, each on
        its own stream, step at the same time from one host thread with no host wait per step.
        :meth:`run` is ``start`` and ``finish`` back to back.
        """
        if not np.isfinite(t_end) or t_end < self.time:
            raise ValueError(f"t_end = {t_end} s lies before the current time {self.time} s")
        self._target = float(t_end)
        self._since = _time.perf_counter()
        self.t_stop.fill_(self._target)
        self._launch_segment()

    def finish(self) -> bool:
        """Read what the steps since :meth:`start` (or the last ``finish``) recorded, waiting for
        them to end, and launch the next steps if ``t_end`` is not reached yet.

        Returns
        -------
        bool
            True once ``t_end`` is reached or a stop was requested (:meth:`request_stop`);
            False when more steps were launched (a full series buffer ended the last ones).

        Raises
        ------
        HealthError
            When a health check fired; the state is that of the step that fired it.
        """
        try:
            self._drain()
            return not self._launch_segment()
        finally:
            now = _time.perf_counter()
            self.wall_s += now - self._since
            self._since = now

    def _launch_segment(self) -> bool:
        """Launch the steps toward the target of :meth:`start`; False if it is reached (or a
        stop was requested) and nothing was launched."""
        if self.time >= self._target * (1.0 - 1e-12) or self.stop_requested:
            return False
        self.keep_going.fill_(1)
        self._advance()
        return True

    def run_steps(self, n_steps: int) -> None:
        """Advance by ``n_steps`` steps (for benchmarks), whatever the simulated time."""
        start = _time.perf_counter()
        target = self.steps + int(n_steps)
        self.step_stop.fill_(target)
        self.t_stop.fill_(np.inf)
        try:
            while self.steps < target and not self.stop_requested:
                self.keep_going.fill_(1)
                self._advance()
                self._drain()
        finally:
            self.step_stop.fill_(_INT_MAX)
            if self.device.is_cuda:
                wp.synchronize_stream(wp.get_stream(self.device))
            self.wall_s += _time.perf_counter() - start

    def request_stop(self) -> None:
        """Make :meth:`run` and :meth:`run_steps` return after the step in progress (for a
        Ctrl-C: safe to call from a signal handler, it only sets a flag).

        The state is then that of a whole step, so :meth:`save_checkpoint` written at that point
        resumes exactly. On the CPU the step loop checks the flag every step; on CUDA the captured
        loop runs on until its output time or a full series buffer (``series_capacity`` steps).
        """
        self.stop_requested = True

    def _state_arrays(self) -> dict:
        """The device arrays that carry the state from one step to the next.

        The pressure is among them: the equation of state rewrites it for fluid (and DBC wall)
        particles only, and the sort by cell does not carry it, so an inlet buffer particle reads
        whatever its slot last held; without it a resumed run with an inlet parts from the
        uninterrupted one in the last bits within a few steps and then visibly (issue 25).
        """
        state = {"pos": self.pos, "vel": self.vel, "rho": self.rho, "press": self.press, "mass": self.mass, "kind": self.kind, "pid": self.pid,
                 "t": self.t, "dt": self.dt, "dt_stable": self.dt_stable, "step_count": self.step_count, "removed": self.cells.removed,
                 "n_clamped": self.n_clamped, "penetration_count": self.penetration_count}
        if self.scheme.walls == "adami":
            state["volume"] = self.volume
        if self.scheme.density_exclude:
            state["excluded"] = self.excluded
        if self.scheme.moving_bodies:
            state["ref_pos"] = self.ref_pos
        if self.scheme.tensile_control:  # the surface marks of the last shifting pass
            state["near_surface"] = self.near_surface
        if self.scheme.wall_normals:  # in the sorted order of the other arrays
            state["wall_normal"] = self.wall_normal
            if self.scheme.moving_bodies:
                state["ref_normal"] = self.ref_normal
        if self.scheme.wall_curvature:
            state.update(curvature_diagonal=self.curvature_diagonal, curvature_off_diagonal=self.curvature_off_diagonal)
            if self.scheme.moving_bodies:
                state.update(ref_curvature_diagonal=self.ref_curvature_diagonal, ref_curvature_off_diagonal=self.ref_curvature_off_diagonal)
        if self.spawned is not None:  # fluid is created in free slots (inlets, a refined level's interface)
            state["next_pid"] = self.next_pid
        if self.scheme.leapfrog:  # the rates of the last evaluation open the next step
            state.update(acc=self.acc, drho=self.drho, visc_rate=self.visc_rate)
            if self.scheme.xsph > 0:
                state["xsph"] = self.xsph
        return state

    def save_checkpoint(self, path, extra: dict | None = None) -> None:
        """Write the solver's state to ``path`` (.npz, written to a temporary file first and then
        renamed, so an interruption never leaves a broken checkpoint). Restore it into a solver
        built from the same scene and physics with :meth:`load_checkpoint`.

        Parameters
        ----------
        path : path-like
            The checkpoint file.
        extra : dict of str to array-like, optional
            The caller's own state at this instant (its time series, what its sampling carries),
            written into the same file so that it can never disagree with the solver's;
            :meth:`load_checkpoint` returns it.
        """
        write_checkpoint(path, self.checkpoint_state(), extra)

    def load_checkpoint(self, path) -> dict:
        """Restore the state written by :meth:`save_checkpoint` (same scene and physics).

        Returns
        -------
        dict
            The ``extra`` arrays saved with it.

        Raises
        ------
        SceneError
            For a file that cannot be read (damaged, truncated), that lacks part of the state, or
            that was written with other settings or another particle count; the solver is
            unchanged then.
        """
        stored, extra = read_checkpoint(path)
        self.check_state(stored, path)
        self.restore_state(stored)
        return extra

    def checkpoint_state(self) -> dict:
        """The solver's state as host arrays (name -> array): what :meth:`restore_state` takes."""
        data = {name: a.numpy() for name, a in self._state_arrays().items()}
        data["scheme"] = np.array(repr(self.scheme))
        for name, series in (("series_t", self._series_t), ("series_dt", self._series_dt), ("series_force", self._series_f), ("series_torque", self._series_m)):
            if series:
                data[name] = np.concatenate(series)
        return data

    def check_state(self, stored: dict, path) -> None:
        """Refuse (:class:`SceneError`, naming ``path``) a stored state that this solver cannot
        take: other settings, a part missing, another particle count."""
        if "scheme" not in stored or str(stored["scheme"]) != repr(self.scheme):
            raise SceneError(f"checkpoint {path} was written with other settings than this run's")
        for name, array in self._state_arrays().items():
            if name not in stored:
                raise SceneError(f"checkpoint {path} lacks the solver's {name!r} (written by another version)")
            if stored[name].shape[:1] != array.shape[:1]:
                raise SceneError(f"checkpoint {path} holds {stored[name].shape[0]} slots of {name!r}, this run {array.shape[0]}")

    def restore_state(self, stored: dict) -> None:
        """Take the state of :meth:`checkpoint_state` (checked by :meth:`check_state`)."""
        for name, array in self._state_arrays().items():
            array.assign(stored[name])
        self._series_t = [stored["series_t"]] if "series_t" in stored else []
        self._series_dt = [stored["series_dt"]] if "series_dt" in stored else []
        self._series_f = [stored["series_force"]] if "series_force" in stored else []
        self._series_m = [stored["series_torque"]] if "series_torque" in stored else []
        self._move_bodies(0.0)
        self._move_inlets(0.0, 0.0)
        self._primed = True

    def device_bytes(self) -> int:
        """Bytes of device memory held by this solver's arrays."""
        arrays = [v for v in vars(self).values() if isinstance(v, wp.array)]
        arrays += [v for v in vars(self.cells).values() if isinstance(v, wp.array)]
        if self.scheme.moving_bodies:
            arrays += [v for v in vars(self.motion).values() if isinstance(v, wp.array)]
        owners = {a.ptr: a.capacity for a in arrays if a.ptr is not None}  # an array lent to the sort counts once
        return int(sum(owners.values()))

    # ------------------------------------------------------------------ reading results
    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.t.numpy()[0])

    @property
    def steps(self) -> int:
        return int(self.step_count.numpy()[0])

    @property
    def penetration_worst(self) -> int:
        """Most fluid particles found inside walls at one health check so far (counted only under a
        ``penetration_allowance``; without one the first stops the run)."""
        return int(self.penetration_count.numpy()[0])

    @property
    def removed(self) -> int:
        """Particles removed for leaving the domain."""
        return int(self.cells.removed.numpy()[0])

    @property
    def density_excluded(self) -> int:
        """Fluid particles removed for leaving the density band (``density_out="exclude"``)."""
        return int(self.excluded.numpy()[0])

    @property
    def dt_clamped(self) -> int:
        """Steps whose dt was raised to dt_min (``dt_min_mode="clamp"``)."""
        return int(self.n_clamped.numpy()[0])

    def interpolate(self, points, min_shepard: float = 0.5) -> PointValues:
        """The fluid's velocity, density and pressure at points, interpolated on the device
        with the linear moving-least-squares fit of :mod:`sph.interpolation`.

        Parameters
        ----------
        points : array_like (n, dim) or (n, 3)
            Points [m] (2D points may omit z).
        min_shepard : float
            Completeness of the kernel support below which a point reads NaN (empty: in air,
            in a thin spray) [-].

        Returns
        -------
        PointValues
            The values at the current time, from the particles sorted at the start of the last
            step (the cells every neighbour loop of that step used).
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if pts.ndim != 2 or pts.shape[1] not in (self.scheme.dim, 3) or not np.all(np.isfinite(pts)):
            raise ValueError(f"interpolation points need {self.scheme.dim} or 3 finite columns (got shape {pts.shape})")
        pts = np.pad(pts, ((0, 0), (0, 3 - pts.shape[1])))
        n = len(pts)
        if not self._cells_sorted:
            self._sort()
        self._loop_positions()
        dev = self.device
        out = [wp.zeros(n, dtype=wp.vec3, device=dev), wp.zeros(n, dtype=float, device=dev), wp.zeros(n, dtype=float, device=dev),
               wp.zeros(n, dtype=float, device=dev), wp.zeros(n, dtype=int, device=dev)]
        args = [wp.array(pts, dtype=wp.vec3d, device=dev), grid_of(self), *out]
        self._launch_neighbour_loop(make_interpolation_kernel(self.scheme), args, 0, n)
        vel, rho, press, shepard, linear = (a.numpy().astype(float) for a in out)
        empty = ~(shepard >= min_shepard)
        vel[empty] = np.nan
        rho[empty] = np.nan
        press[empty] = np.nan
        return PointValues(vel, rho, press, shepard, linear.astype(bool))

    def fields(self) -> Fields:
        """Fields of the live particles (fluid, boundary, inlet buffers) ordered by particle id:
        the scene's particles first, in the order they were added, then those inlets created."""
        pid = self.pid.numpy()
        kind_all = self.kind.numpy()
        live = np.flatnonzero((pid >= 0) & (kind_all != int(REMOVED)))
        order = live[np.argsort(pid[live])]
        get = lambda a: a.numpy()[order]
        kind = kind_all[order]
        return Fields(
            pid=pid[order],
            time=self.time,
            dim=self.scheme.dim,
            position=get(self.pos),
            velocity=get(self.vel).astype(np.float64),
            density=get(self.rho).astype(np.float64),
            pressure=get(self.press).astype(np.float64),
            mass=get(self.mass).astype(np.float64),
            kind=kind,
        )

    def body_loads(self) -> BodyLoads:
        """Force and torque time series of the tracked bodies (with a symmetry plane, of each
        body and its mirror image: :func:`sph.mirror.whole_body_loads`)."""
        t = np.concatenate(self._series_t) if self._series_t else np.zeros(0)
        dt = np.concatenate(self._series_dt) if self._series_dt else np.zeros(0)
        nb = max(self.n_bodies, 1)
        f = np.concatenate(self._series_f) if self._series_f else np.zeros((len(t), nb, 3))
        m = np.concatenate(self._series_m) if self._series_m else np.zeros((len(t), nb, 3))
        names = [b.name for b in self.scene.bodies]
        if self.scene.mirror is not None and len(t):
            points = np.array([b.axis_point for b in self.scene.bodies] or [(0.0, 0.0, 0.0)], float)
            f, m = whole_body_loads(f, m, points[None, : f.shape[1]], *self.scene.mirror)
        axes = np.array([b.axis for b in self.scene.bodies]) if self.scene.bodies else np.zeros((0, 3))
        return BodyLoads(time=t, dt=dt, names=names, force=f[:, : self.n_bodies], torque=m[:, : self.n_bodies], axes=axes)
