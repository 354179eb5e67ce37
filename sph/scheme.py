"""The compile-time description of a scene's scheme: what gets baked into its kernels.

A :class:`Scheme` is hashable; every kernel factory is cached on it, so a second run of the same
scheme in one process reuses the compiled kernels (Warp also caches them on disk).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from sph.eos import tait_stiffness
from sph.mirror import mirror_functions
from sph.settings import ArtificialViscosity, Physics


def _shifting_fields(physics: Physics, dp: float) -> dict:
    """The Scheme fields of :attr:`Physics.shifting`: its coefficient CFL Ma (2h)^2 [m^2] with
    Ma = u_max / c0 (1 / c0_factor where only c0 is set), and its constants."""
    shift = physics.shifting
    if shift is None:
        return {}
    mach = physics.u_max / physics.speed_of_sound if physics.u_max is not None else 1.0 / physics.c0_factor
    return dict(
        shift_coefficient=physics.cfl * mach * (2.0 * physics.h_over_dp * dp) ** 2,
        shift_tensile=shift.tensile,
        shift_exponent=shift.exponent,
        shift_surface=shift.surface,
        shift_bulk=shift.bulk,
    )


@dataclass(frozen=True)
class Scheme:
    dim: int
    kernel: str
    h: float
    dp: float
    rho0: float
    c0: float
    gamma: float
    gravity: tuple
    walls: str  # "adami" | "dbc"
    artificial_alpha: float  # < 0: laminar
    laminar_nu: float
    ddt_delta: float  # 0: no density diffusion
    ddt_fourtakas: bool
    xsph: float
    wall_viscosity: float
    wall_suction: str  # see Physics.wall_suction
    moving_bodies: bool
    tracked_bodies: bool
    cfl: float
    dt_fixed: float  # 0: adaptive
    dt_min: float
    dt_clamp: bool
    rho_low: float
    rho_high: float
    density_exclude: bool
    health_every: int
    penetration_allowance: int
    dbc_steps: int
    shepard_every: int
    kernel_correction: bool
    sps: bool
    cells_per_support: int
    mirror_axis: int = -1  # the axis normal to a plane of symmetry; -1: none
    mirror_plane: float = 0.0  # its coordinate [m]
    integrator: str = "symplectic"  # "symplectic" | "leapfrog"
    shift_coefficient: float = 0.0  # CFL Ma (2h)^2 [m^2]; 0: no particle shifting
    shift_tensile: float = 0.2
    shift_exponent: int = 4
    shift_surface: float = 0.4
    shift_bulk: float = 0.75
    tensile_control: bool = False  # Sun et al. (2018) p_j - p_i for p_i < 0 in the bulk
    riemann_limiter: float = -1.0  # < 0: no Riemann solver; the limiter's eta (1e30 for inf)
    riemann_wall_normal: bool = False  # the walls' Riemann problem along their normals
    riemann_wall_limiter: float = -1.0  # the limiter's eta against walls (1e30 for inf)
    riemann_wall_limiter_tension: bool = False  # the walls' limiter only where the wall's pressure is <= 0
    smooth_walls: bool = False  # fluid-wall pressure and continuity terms along the wall normals
    trim_rows: bool = False  # the neighbour loops' rows of cells trimmed to the support
    row_masks: bool = False  # each row's neighbours marked first, their pairs evaluated after
    fast_math: bool = False  # the interaction kernel compiled for CUDA with fast math
    wall_curvature: bool = False  # Adami wall pressure with the centripetal load of curved walls

    @property
    def wall_normals(self) -> bool:
        """Whether the walls' normals are carried (the Riemann walls, the smooth walls, the walls'
        curvature)."""
        return self.riemann_wall_normal or self.smooth_walls or self.wall_curvature

    @property
    def riemann_wall_footprint(self) -> bool:
        """Whether the walls' Riemann problem is posed along the normal at the fluid's footprint,
        n_w + (G - d G^2) r_wf with d = n_w . r_wf, where the walls' curvature G is known, rather
        than the wall particle's n_w."""
        return self.riemann_wall_normal and self.wall_curvature

    @property
    def pair_normals(self) -> bool:
        """Whether the fluid-wall pair terms read the walls' normals (the Riemann walls posed
        along them, the smooth walls); the walls' curvature needs them in the wall state only."""
        return self.riemann_wall_normal or self.smooth_walls

    @classmethod
    def from_physics(cls, physics: Physics, dim: int, dp: float, moving: bool, tracked: bool, mirror=None, cuda: bool = False) -> "Scheme":
        """The scheme of ``physics`` for a scene of dimension ``dim`` and spacing ``dp`` [m], with
        or without moving and load-tracked bodies and a plane of symmetry ``mirror`` (axis,
        coordinate [m]); ``cuda``: its kernels run on a CUDA device (``Physics.row_masks`` and
        ``Physics.fast_math`` apply there)."""
        g = physics.gravity if physics.gravity is not None else ((0.0, -9.81, 0.0) if dim == 2 else (0.0, 0.0, -9.81))
        if dim == 2:
            g = (g[0], g[1], 0.0)
        visc = physics.viscosity
        ddt = physics.density_diffusion
        return cls(
            dim=dim,
            kernel=physics.kernel,
            h=physics.h_over_dp * dp,
            dp=dp,
            rho0=physics.rho0,
            c0=physics.speed_of_sound,
            gamma=physics.gamma,
            gravity=tuple(float(v) for v in g),
            walls=physics.walls,
            artificial_alpha=visc.alpha if isinstance(visc, ArtificialViscosity) else -1.0,
            laminar_nu=0.0 if isinstance(visc, ArtificialViscosity) else visc.nu,
            ddt_delta=0.0 if ddt is None else ddt.delta,
            ddt_fourtakas=ddt is not None and ddt.form == "fourtakas",
            xsph=physics.xsph,
            wall_viscosity=physics.wall_viscosity,
            wall_suction=physics.wall_suction,
            moving_bodies=moving,
            tracked_bodies=tracked,
            cfl=physics.cfl,
            dt_fixed=physics.dt_fixed or 0.0,
            dt_min=physics.dt_min,
            dt_clamp=physics.dt_min_mode == "clamp",
            rho_low=physics.density_bounds[0] * physics.rho0,
            rho_high=physics.density_bounds[1] * physics.rho0,
            density_exclude=physics.density_out == "exclude",
            health_every=physics.health_every,
            penetration_allowance=physics.penetration_allowance,
            dbc_steps=physics.dbc_steps,
            shepard_every=physics.shepard_every,
            kernel_correction=physics.kernel_correction,
            sps=not isinstance(visc, ArtificialViscosity) and visc.sps,
            cells_per_support=physics.cells_per_support,
            trim_rows=physics.trim_rows,
            row_masks=cuda if physics.row_masks is None else physics.row_masks,
            fast_math=physics.fast_math and cuda,
            wall_curvature=physics.wall_curvature,
            mirror_axis=-1 if mirror is None else int(mirror[0]),
            mirror_plane=0.0 if mirror is None else float(mirror[1]),
            integrator=physics.integrator,
            **_shifting_fields(physics, dp),
            tensile_control=physics.tensile_control,
            riemann_limiter=-1.0 if physics.riemann is None else min(physics.riemann.limiter, 1.0e30),
            riemann_wall_normal=physics.riemann is not None and physics.riemann.wall == "normal",
            riemann_wall_limiter=-1.0 if physics.riemann is None else min(physics.riemann.limiter if physics.riemann.wall_limiter is None else physics.riemann.wall_limiter, 1.0e30),
            riemann_wall_limiter_tension=physics.riemann is not None and physics.riemann.wall_limiter_where == "tension",
            smooth_walls=physics.smooth_walls,
        )

    def __post_init__(self):
        # captured constants must be plain Python numbers for Warp's code generation
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.type == "float":
                object.__setattr__(self, f.name, float(v))
            elif f.type == "int":
                object.__setattr__(self, f.name, int(v))

    @property
    def b(self) -> float:
        """Tait stiffness [Pa]."""
        return float(tait_stiffness(self.c0, self.rho0, self.gamma))

    @property
    def support(self) -> float:
        """Kernel support radius 2h [m]."""
        return 2.0 * self.h

    @property
    def cell(self) -> float:
        """Cell edge of the neighbour grid [m]: the support over ``cells_per_support``."""
        return self.support / self.cells_per_support

    @property
    def mirror(self):
        """Warp functions of the symmetry plane (:func:`sph.mirror.mirror_functions`)."""
        return mirror_functions(self.mirror_axis, self.mirror_plane, self.support)

    @property
    def leapfrog(self) -> bool:
        """One rate evaluation a step (kick-drift-kick) instead of the symplectic two."""
        return self.integrator == "leapfrog"

    @property
    def shifting(self) -> bool:
        """Particle shifting after every step (:mod:`sph.shifting`)."""
        return self.shift_coefficient > 0.0

    @property
    def riemann(self) -> bool:
        """Pair fluxes from the Riemann solver (:class:`sph.settings.RiemannSolver`)."""
        return self.riemann_limiter >= 0.0

    @property
    def laminar(self) -> bool:
        return self.artificial_alpha < 0.0

    @property
    def fluid_mass(self) -> float:
        return self.rho0 * self.dp**self.dim
