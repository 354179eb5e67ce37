"""Physics and numerics settings of a run, validated on construction.

Every choice names its source; defaults follow DualSPHysics 5 where the founding thesis (Furnes
2013, NTNU MSc thesis) used it, and the modern options (Fourtakas density diffusion, Adami
walls) where the thesis found DualSPHysics v2 lacking.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from sph.kernels import KERNELS

INTEGRATORS = ("symplectic", "leapfrog")
"""Time integrators of :attr:`Physics.integrator` (:mod:`sph.integrator`)."""


WALL_SUCTION = ("allowed", "wall_pressure_floored", "pair_floored")
"""Values of :attr:`Physics.wall_suction`, from none floored to both floors."""


class SettingsError(ValueError):
    """A setting is impossible; the message names it."""


def _require(cond: bool, message: str) -> None:
    if not cond:
        raise SettingsError(message)


@dataclass(frozen=True)
class ArtificialViscosity:
    """Monaghan (1992) artificial viscosity, Pi_ij = -alpha c0 mu_ij / rho_ij.

    Parameters
    ----------
    alpha : float
        Viscosity coefficient [-] (thesis range 1e-3 ... 0.1).
    """

    alpha: float = 0.01

    def __post_init__(self):
        _require(math.isfinite(self.alpha) and self.alpha >= 0.0, f"viscosity alpha must be >= 0 (got {self.alpha})")


@dataclass(frozen=True)
class LaminarViscosity:
    """Laminar viscosity of Lo & Shao (2002) (Morris et al. 1997 form).

    Parameters
    ----------
    nu : float
        Kinematic viscosity [m^2/s] (water at 20 C: 1.0e-6).
    sps : bool
        Add the sub-particle-scale turbulence stress of Dalrymple & Rogers (2006) (see
        :mod:`sph.turbulence`).
    """

    nu: float = 1.0e-6
    sps: bool = False

    def __post_init__(self):
        _require(math.isfinite(self.nu) and self.nu >= 0.0, f"kinematic viscosity nu must be >= 0 (got {self.nu})")


@dataclass(frozen=True)
class DensityDiffusion:
    """delta-SPH density diffusion.

    Parameters
    ----------
    delta : float
        Diffusion coefficient [-] (0.1 is the usual value).
    form : {"fourtakas", "molteni"}
        ``fourtakas``: Fourtakas et al. (2019), Comput. Fluids 190, 346, the dynamic density
        difference with the hydrostatic part removed, so hydrostatics stay exact near walls;
        ``molteni``: Molteni & Colagrossi (2009), Comput. Phys. Commun. 180, 861.
    """

    delta: float = 0.1
    form: str = "fourtakas"

    def __post_init__(self):
        _require(self.form in ("fourtakas", "molteni"), f"density diffusion form must be 'fourtakas' or 'molteni' (got {self.form!r})")
        _require(math.isfinite(self.delta) and self.delta >= 0.0, f"density diffusion delta must be >= 0 (got {self.delta})")


@dataclass(frozen=True)
class RiemannSolver:
    """Pair fluxes from a linearised Riemann solver with a low-dissipation limiter.

    The weakly compressible SPH of Zhang, Hu & Adams (2017), J. Comput. Phys. 335, 605-620: each
    pair i-j is a one-dimensional Riemann problem along e_ij = r_ij / |r_ij|, whose acoustic
    (linearised) solution gives the interface pressure and velocity

        P* = (p_i + p_j) / 2 + beta rho_ij du_ij / 2,
        v* = (v_i + v_j) / 2 + (p_j - p_i) / (2 rho_ij c0) e_ij,

    with du_ij = (v_j - v_i) . e_ij the speed at which the pair closes, rho_ij the mean density
    and beta = min(limiter max(du_ij, 0), c0) the low-dissipation limiter: no dissipation
    for a pair that separates, and one quadratic in du_ij, not linear as Monaghan's artificial
    viscosity, for a pair that closes slowly. The momentum equation takes
    dv_i/dt = -2 sum_j m_j P* / (rho_i rho_j) grad_i W_ij and the continuity equation
    d rho_i/dt = 2 rho_i sum_j (m_j / rho_j) (v_i - v*) . grad_i W_ij, whose pressure term is a
    density diffusion. Two choices here where the paper leaves room: the pressure jump of v* is
    taken without its hydrostatic part, p_j - p_i + rho0 g . r_ij, as Fourtakas et al. (2019),
    Comput. Fluids 190, 346 do for delta-SPH, so that water at rest stays at rest next to walls
    and free surfaces; and against an Adami wall particle the right state is the wall
    particle's own (the pressure and density extrapolated by :mod:`sph.walls`).

    Against walls the velocity jump is chosen by ``wall``. ``"normal"``: the wall's Riemann
    problem is posed along the wall particle's normal n_w with the fluid's normal velocity
    mirrored in the wall, as Zhang et al. (2017) pose it, so du = 2 (v_w - v_i) . n_w, the
    speed at which the fluid closes on its image: water striking a wall is dissipated, water
    sliding along it is not (a free-slip wall for the solver's dissipation). A wall particle
    answers only the water on its normal's side (n_w . (x_i - x_w) > 0): behind it, the far rows
    of a filled solid or water in a step of the lattice, du along n_w has the wrong sign, and
    the acoustic answer pushed water leaving the wall after it (the 2D bucket's film left at
    1.74 of its relative speed). With :attr:`Physics.wall_curvature` the normal is the one at
    the water's footprint on the curved wall, not the wall particle's own. ``"own"``: du along
    e_ij with the wall particle's own velocity, scaled by :attr:`Physics.wall_viscosity` as the
    artificial viscosity is; with ``wall_viscosity = 0`` the walls then dissipate nothing, and a
    3D jet striking a curved wall at jet/dp = 10 rang with pressures of +-200 kPa next to it
    and pushed particles into it (the vane's penetration check, 7.5 ms). The mirrored velocity
    along e_ij instead of n_w would double du, and for a sheet sliding along a wall of discrete
    particles at speed V that closing speed is of order V towards every wall particle ahead: a
    friction of order rho eta V^2, many times the sheet's dynamic pressure (measured on the 2D
    vane: the force 21 % above the momentum balance, 13 % of the flow sprayed off).

    With it, set the artificial viscosity's alpha to 0 (or use :class:`LaminarViscosity` at the
    water's nu) and the density diffusion off: the solver carries both dissipations.

    Parameters
    ----------
    limiter : float
        The limiter's coefficient eta in beta = min(eta max(du, 0), c0) [-] (the paper's 3);
        ``math.inf`` takes beta = c0 for every closing pair, the full dissipation of the acoustic
        solver.
    wall : {"normal", "own"}
        The velocity jump against walls (above).
    wall_limiter : float or None
        ``wall = "normal"`` only: the limiter's eta against walls; None takes ``limiter``.
        ``math.inf`` gives the full acoustic solution of water striking a rigid wall,
        P* = p + rho c0 du / 2 for every closing speed du: water closing on a wall at 1 m/s
        meets 200 kPa at c0 = 200 m/s, where the limited form gives 3 kPa, while water sliding
        along it (du = 0) still feels nothing. A film in tension (its continuity density below
        rho0, the free sheet of one or two particles) gets no push from an Adami wall, whose
        pressure is extrapolated from that of the water and floored at 0; the closing speed is
        then the wall's only answer to the film's centrifugal load.
    wall_limiter_where : {"always", "tension"}
        Where ``wall_limiter`` applies. ``"tension"``: only to pairs whose wall pressure is not
        positive (an Adami wall's pressure floored at 0: the water at the wall in tension, as a
        film of one or two particles is), the pair's ``limiter`` elsewhere. Where the water's
        own pressure carries the wall's load, the unlimited answer to its approach adds a load
        of order rho c0 u_n, u_n the first layer's approach speed of a smooth flow, of order
        U dp / L: in a stagnation flow it carried part of the plate's load and the stagnation
        pressure read 16-39 % low (docs/stability.md). With ``"tension"`` it acts only where
        the wall's pressure gives nothing.
    """

    limiter: float = 3.0
    wall: str = "normal"
    wall_limiter: float | None = None
    wall_limiter_where: str = "always"

    def __post_init__(self):
        _require(isinstance(self.limiter, (int, float)) and not math.isnan(self.limiter) and self.limiter >= 0.0, f"riemann limiter must be a number >= 0 (inf: no limiter) (got {self.limiter!r})")
        _require(self.wall in ("normal", "own"), f"riemann wall must be 'normal' or 'own' (got {self.wall!r})")
        _require(self.wall_limiter is None or (isinstance(self.wall_limiter, (int, float)) and not math.isnan(self.wall_limiter) and self.wall_limiter >= 0.0), f"riemann wall_limiter must be a number >= 0 or None (got {self.wall_limiter!r})")
        _require(self.wall_limiter is None or self.wall == "normal", f"riemann wall_limiter needs wall = 'normal': the 'own' walls take the pair's limiter (got wall = {self.wall!r})")
        _require(self.wall_limiter_where in ("always", "tension"), f"riemann wall_limiter_where must be 'always' or 'tension' (got {self.wall_limiter_where!r})")
        _require(self.wall_limiter_where == "always" or self.wall_limiter is not None, "riemann wall_limiter_where = 'tension' needs a wall_limiter: without one the walls take the pair's limiter everywhere")


@dataclass(frozen=True)
class ParticleShifting:
    """Particle shifting with free-surface detection, the PST of delta-plus-SPH.

    Sun, Colagrossi, Marrone & Zhang (2017), Comput. Methods Appl. Mech. Eng. 315, 25-49: each step
    every fluid particle moves by dr_i = -CFL Ma (2h)^2 sum_j [1 + R (W_ij / W(dp))^n] grad_i W_ij V_j,
    along the free surface only where the smallest eigenvalue lambda of its moment matrix lies in
    [``surface``, ``bulk``], not at all below ``surface`` (see :mod:`sph.shifting`). Ma is
    u_max / c0 (1 / c0_factor where only c0 is set: the c0 = k U_max rule).

    Parameters
    ----------
    tensile : float
        R of the tensile term [-] (the paper's 0.2).
    exponent : int
        n of the tensile term [-] (the paper's 4).
    surface : float
        lambda below which a particle is a splash and is not shifted [-] (the paper's 0.4).
    bulk : float
        lambda above which a particle is in the bulk and is shifted fully [-] (the paper's 0.75).
    """

    tensile: float = 0.2
    exponent: int = 4
    surface: float = 0.4
    bulk: float = 0.75

    def __post_init__(self):
        _require(math.isfinite(self.tensile) and self.tensile >= 0.0, f"shifting tensile must be >= 0 (got {self.tensile})")
        _require(isinstance(self.exponent, int) and self.exponent >= 1, f"shifting exponent must be a whole number >= 1 (got {self.exponent!r})")
        _require(0.0 <= self.surface <= self.bulk <= 1.0, f"shifting thresholds must satisfy 0 <= surface <= bulk <= 1 (got {self.surface}, {self.bulk})")


@dataclass(frozen=True)
class Physics:
    """Settings of the SPH scheme.

    Parameters
    ----------
    kernel : {"wendland", "cubic"}
        Smoothing kernel (support 2h).
    h_over_dp : float
        Smoothing length over particle spacing [-].
    rho0 : float
        Reference density [kg/m^3].
    c0 : float or None
        Speed of sound [m/s]; None takes ``c0_factor * u_max``.
    u_max : float or None
        Expected maximum flow speed [m/s], used when c0 is None.
    c0_factor : float
        k in c0 = k U_max [-] (Monaghan 1994: 10).
    gamma : float
        Tait exponent [-].
    gravity : tuple of float or None
        Gravity vector [m/s^2]; None is 9.81 m/s^2 along -y in 2D (x-y plane) and -z in 3D.
        2D scenes use the first two components.
    viscosity : ArtificialViscosity or LaminarViscosity
        Momentum dissipation.
    density_diffusion : DensityDiffusion or None
        delta-SPH term; None switches it off (the thesis's scheme).
    riemann : RiemannSolver or None
        Pair pressure and continuity fluxes from the low-dissipation Riemann solver of Zhang, Hu
        & Adams (2017); None is the standard symmetric form (Monaghan 1992).
    shifting : ParticleShifting or None
        Particle shifting with free-surface detection of delta-plus-SPH (Sun et al. 2017) after
        every step; None: none.
    tensile_control : bool
        Tensile instability control of Sun, Colagrossi, Marrone, Antuono & Zhang (2018), Comput. Phys.
        Commun. 224, 63-80, sec. 2.1: a fluid particle i with p_i < 0 away from the free surface
        takes the pressure term of its pairs (walls included) with p_j - p_i instead of
        p_j + p_i: zero for a uniform tension, so a stretched particle arrangement is not pulled
        into clumps. The form is first-order consistent but conserves momentum only where the
        pressures are positive; the loads on walls are still summed from the wall particles'
        side with the symmetric form, the pull of water under tension. On and under the free
        surface (shifting's detection: lambda <= ``shifting.bulk`` within a support) the
        symmetric form stays: there the negative pressure of a truncated kernel is not tension
        of the water. Needs ``shifting`` for the detection.
    smooth_walls : bool
        Adami walls only: the pressure and continuity terms of every fluid-wall pair take the
        kernel gradient's component along the wall particle's normal n_w (into the fluid),
        (grad W . n_w) n_w, so that a wall pushes water along its normal only, as a smooth
        surface does. With the full gradient a wall of discrete particles is rough at the scale
        of dp: water sliding along it passes over one wall particle after another and each
        pushes it back as well as away, a drag that grows with the pressure on the wall and
        takes a thin sheet's speed (the 3D vane at jet/dp = 5 kept 0.37 of its speed with it,
        0.77 without, docs/validation.md). The semi-analytical walls of Ferrand, Laurence,
        Rogers, Violeau & Kassiotis (2013), Int. J. Numer. Meth. Fluids 71, 446-472, have this
        property by construction: their wall term is the gradient of the kernel's missing
        volume, normal to a plane wall. The pair forces stay equal and opposite (momentum is
        conserved; their line of action is the normal rather than the line between the pair);
        the viscous terms keep the full gradient, so a wall's friction is what
        ``wall_viscosity`` gives it. Only water on the side its normal points to sees a wall
        particle as smooth: a solid filled with particles (a bucket's shell, a splitter's
        wedge) gives its far rows the normals of its other faces, which may lie along the
        wetted face, and water pushed along them went through the 2D bucket's wall; for water
        behind its normal a wall particle pushes along the line between them, as a rough one.
    wall_curvature : bool
        Adami walls only: the extrapolated wall pressure also carries the centripetal load of
        water sliding along a curved wall, rho_f (u_t^T grad n u_t)(n_w . r_wf) summed with eq.
        27's body force (:mod:`sph.walls`), from the kinematic condition D(u . n)/Dt = 0 at a
        wall: a film of thickness t turning at speed V on a wall of radius R presses on it with
        about rho V^2 t / R. Eq. 27 takes that load only from the water's own pressure, which in
        a film one or two particles thick is a free surface's, about zero: the thin film then
        sinks into a curved wall (the trough vane and the static bucket at 1.25 mm stop on the
        penetration check, docs/validation.md). The normals' gradient is estimated once from the
        walls' own normals (:func:`sph.walls.wall_curvature`) where the bodies stand at the
        start, and turned with moving bodies, whose frame adds Coriolis' term. With it the
        walls' Riemann problem (:class:`RiemannSolver`, ``wall = "normal"``) is posed along the
        normal at the water's footprint, n_w + G (I + d G)^-1 r_t (d = n_w . r_wf, r_t the
        water's offset along the wall), to first order in d G, rather than the wall
        particle's own n_w: along n_w, water sliding along a curved wall closes on every wall
        particle ahead of it at 2 V sin(delta), delta the angle between the two normals, and
        the acoustic answer to that brakes it (tests/sph/test_riemann.py).
    walls : {"adami", "dbc"}
        ``adami``: Adami, Hu & Adams (2012), J. Comput. Phys. 231, 7057 (pressure extrapolated
        from the fluid, with the wall's acceleration); ``dbc``: dynamic boundary particles of
        Crespo et al. (2007), the thesis's walls.
    dbc_steps : int
        DBC only: boundary densities are updated every ``dbc_steps`` steps (DualSPHysics v2).
    xsph : float
        XSPH epsilon (Monaghan 1989) [-]; 0 disables it.
    wall_suction : {"allowed", "wall_pressure_floored", "pair_floored"}
        Adami walls only: whether a wall may pull water towards it. ``allowed``: the wall
        pressure p_w extrapolated from the fluid (Adami, Hu & Adams 2012, eq. 27) may be
        negative, as in the paper. ``wall_pressure_floored``: p_w = max(p_w, 0), so that a wall
        pushes water but never pulls it: a sheet leaving a lip at speed separates at zero
        pressure instead of wrapping round the lip by the suction of the wall; DualSPHysics
        keeps the density of its boundary particles at or above rho0 for the same reason
        (Crespo et al. 2015, Comput. Phys. Commun. 187, 204). ``pair_floored``: p_w floored
        as well as the pressure sum of every fluid-wall pair, p_i + p_w = max(p_i + p_w, 0),
        so that water next to a wall cannot pull itself onto it by its own tension either: a
        free-surface particle's truncated kernel sum reads rho < rho0, p < 0 (Colagrossi,
        Antuono & Le Touzé 2009, Phys. Rev. E 79, 056701), and with only the wall floored at 0
        such a pair still attracts.
    wall_viscosity : float
        Factor on the viscous term between fluid and wall particles [-]: 1 applies the fluid's
        viscosity against the walls, 0 makes them free-slip for it (DualSPHysics's
        ``ViscoBoundFactor``, Crespo et al. 2015, Comput. Phys. Commun. 187, 204). The
        artificial viscosity acts as a kinematic viscosity alpha h c0 / 8 (Monaghan 2005),
        orders of magnitude above water's at practical resolutions; against a wall it grows a
        boundary layer that is an artefact of the resolution, not of the water.
    shepard_every : int
        Shepard density filter every N steps (0: off), as in DualSPHysics v2.
    kernel_correction : bool
        Bonet & Lok (1999) kernel gradient correction of the fluid particles' gradients.
    cells_per_support : {1, 2}
        Neighbour-grid cells per kernel support 2h: 1 searches 3^dim cells of edge 2h, 2
        searches 5^dim cells of edge h (in 3D 42 % fewer candidate pairs for the same neighbours).
    trim_rows : bool
        Trim each row of cells a neighbour loop searches to the kernel support's sphere about
        the particle (:func:`sph.neighbour_loop.trimmed_neighbour_row`): in 3D a third of the
        candidates with ``cells_per_support = 2``, a quarter with 1, are never read; the pairs
        visited and their order are unchanged, so the results are bit for bit the same. The
        arithmetic per row costs more than the candidates it skips on the CPU (8-10 % slower on
        SPHERIC-2, docs/performance.md), hence off by default.
    row_masks : bool or None
        Split each row of cells a neighbour loop searches into two passes: the first tests the
        candidates and marks those within the support in a 64-bit mask, the second evaluates
        the pair terms of the marked ones (:func:`sph.neighbour_loop.masked_row`). On a GPU the
        32 threads of a warp run the pair terms together: in one pass a warp evaluates them for
        every candidate where any of its threads has a neighbour (in 3D about twice as often as
        each thread has neighbours), in two passes only as often as its busiest thread has them
        (the "while-while" lesson of Aila & Laine 2009, Proc. High Performance Graphics 145).
        The pairs and their order are unchanged, so the results are bit for bit the same. None:
        on for CUDA devices, off on the CPU, where a thread has no warp to wait for and the
        second pass only repeats the separation of each neighbour.
    fast_math : bool
        Compile the interaction kernel for CUDA with fast math (approximate division and square
        root, denormals flushed to zero: NVCC's ``--use_fast_math``): the pair terms' quotients
        cost a third of their IEEE-rounded form. The float32 pair terms change by a few units in
        the last place; the CPU build is unaffected.
    cfl : float
        Courant number of the adaptive time step (Monaghan & Kos 1999) [-].
    integrator : {"symplectic", "leapfrog"}
        Time integration (:mod:`sph.integrator`). ``symplectic``: the position-Verlet
        predictor-corrector of DualSPHysics (Crespo et al. 2015), two rate evaluations a step;
        ``leapfrog``: the kick-drift-kick leapfrog (velocity Verlet, Swope et al. 1982), one rate
        evaluation a step, the rates that close a step opening the next. Both are second order
        and time-reversible for forces of the positions alone; the leapfrog evaluates the
        velocity-dependent terms (viscosity, the density rate) with the half-step velocity.
    dt_fixed : float or None
        Force a constant time step [s] (for stability studies); None is adaptive.
    dt_min : float
        Minimum time step [s]: below it the run stops (``dt_min_mode="stop"``) or the step is
        clamped to it (``"clamp"``, DualSPHysics v2 behaviour).
    dt_min_mode : {"stop", "clamp"}
    density_bounds : tuple of float
        Allowed rho/rho0 range of fluid particles [-]; what happens outside it is ``density_out``.
    density_out : {"stop", "exclude"}
        ``stop``: a fluid particle outside ``density_bounds`` stops the run (a health check);
        ``exclude``: it is removed from the run and counted (:attr:`sph.Solver.density_excluded`),
        DualSPHysics's RhopOut (Crespo et al. 2015, Comput. Phys. Commun. 187, 204; its band is
        700-1300 kg/m^3): a droplet or sheet edge stretched below the band carries no physics
        the scheme resolves, and its loss is reported as mass, never hidden.
    health_every : int
        Steps between health checks.
    penetration_allowance : int
        Fluid particles that may be found inside walls at one health check before the run stops
        [-] (0: the first one stops it). A sharp convex edge (a lip, an inlet edge, the open end
        of a channel) sheds single particles a spacing into the wall at coarse resolutions; the
        worst count seen is reported (:attr:`sph.Solver.penetration_worst`), so an allowance
        never hides a leak: more than it stops the run as before.
    """

    kernel: str = "wendland"
    h_over_dp: float = 1.7
    rho0: float = 1000.0
    c0: float | None = None
    u_max: float | None = None
    c0_factor: float = 10.0
    gamma: float = 7.0
    gravity: tuple | None = None
    viscosity: ArtificialViscosity | LaminarViscosity = field(default_factory=ArtificialViscosity)
    density_diffusion: DensityDiffusion | None = field(default_factory=DensityDiffusion)
    riemann: RiemannSolver | None = None
    shifting: ParticleShifting | None = None
    tensile_control: bool = False
    smooth_walls: bool = False
    wall_curvature: bool = False
    walls: str = "adami"
    dbc_steps: int = 1
    xsph: float = 0.0
    wall_viscosity: float = 1.0
    wall_suction: str = "allowed"
    shepard_every: int = 0
    kernel_correction: bool = False
    cells_per_support: int = 2
    trim_rows: bool = False
    row_masks: bool | None = None
    fast_math: bool = True
    cfl: float = 0.2
    integrator: str = "symplectic"
    dt_fixed: float | None = None
    dt_min: float = 1.0e-9
    dt_min_mode: str = "stop"
    density_bounds: tuple = (0.8, 1.25)
    density_out: str = "stop"
    health_every: int = 10
    penetration_allowance: int = 0

    def __post_init__(self):
        _require(self.kernel in KERNELS, f"kernel must be one of {KERNELS} (got {self.kernel!r})")
        _require(isinstance(self.penetration_allowance, int) and self.penetration_allowance >= 0, f"penetration_allowance must be a whole number >= 0 (got {self.penetration_allowance!r})")
        _require(1.0 <= self.h_over_dp <= 4.0, f"h_over_dp must lie in [1, 4] (got {self.h_over_dp})")
        _require(self.rho0 > 0.0, f"rho0 must be > 0 (got {self.rho0})")
        _require(self.c0 is not None or self.u_max is not None, "give the speed of sound c0 or the expected maximum speed u_max")
        if self.c0 is not None:
            _require(math.isfinite(self.c0) and self.c0 > 0.0, f"c0 must be > 0 (got {self.c0})")
        if self.u_max is not None:
            _require(math.isfinite(self.u_max) and self.u_max > 0.0, f"u_max must be > 0 (got {self.u_max})")
        _require(self.c0_factor > 0.0, f"c0_factor must be > 0 (got {self.c0_factor})")
        _require(self.gamma >= 1.0, f"gamma must be >= 1 (got {self.gamma})")
        if self.gravity is not None:
            _require(len(self.gravity) == 3 and all(math.isfinite(g) for g in self.gravity), f"gravity must be three finite numbers (got {self.gravity})")
        _require(self.riemann is None or isinstance(self.riemann, RiemannSolver), f"riemann must be a RiemannSolver or None (got {self.riemann!r})")
        _require(self.riemann is None or self.walls == "adami", "the Riemann solver needs walls = 'adami': its wall state is the extrapolated one of Adami et al. (2012)")
        _require(self.shifting is None or isinstance(self.shifting, ParticleShifting), f"shifting must be a ParticleShifting or None (got {self.shifting!r})")
        _require(isinstance(self.tensile_control, bool), f"tensile_control must be true or false (got {self.tensile_control!r})")
        _require(not self.tensile_control or self.shifting is not None, "tensile_control needs shifting: it is switched off on and under the free surface that shifting detects")
        _require(isinstance(self.smooth_walls, bool), f"smooth_walls must be true or false (got {self.smooth_walls!r})")
        _require(not self.smooth_walls or self.walls == "adami", "smooth_walls needs walls = 'adami': the dynamic boundary particles of DBC carry no normals")
        _require(isinstance(self.wall_curvature, bool), f"wall_curvature must be true or false (got {self.wall_curvature!r})")
        _require(not self.wall_curvature or self.walls == "adami", "wall_curvature needs walls = 'adami': it is a term of their extrapolated pressure")
        _require(self.walls in ("adami", "dbc"), f"walls must be 'adami' or 'dbc' (got {self.walls!r})")
        _require(self.dbc_steps >= 1, f"dbc_steps must be >= 1 (got {self.dbc_steps})")
        _require(0.0 <= self.xsph <= 1.0, f"xsph epsilon must lie in [0, 1] (got {self.xsph})")
        _require(math.isfinite(self.wall_viscosity) and 0.0 <= self.wall_viscosity <= 1.0, f"wall_viscosity must lie in [0, 1] (got {self.wall_viscosity})")
        _require(self.wall_suction in WALL_SUCTION, f"wall_suction must be 'allowed', 'wall_pressure_floored' or 'pair_floored' (got {self.wall_suction!r})")
        _require(self.cells_per_support in (1, 2), f"cells_per_support must be 1 or 2 (got {self.cells_per_support})")
        _require(isinstance(self.trim_rows, bool), f"trim_rows must be true or false (got {self.trim_rows!r})")
        _require(self.row_masks is None or isinstance(self.row_masks, bool), f"row_masks must be true, false or None (got {self.row_masks!r})")
        _require(isinstance(self.fast_math, bool), f"fast_math must be true or false (got {self.fast_math!r})")
        _require(self.shepard_every >= 0, f"shepard_every must be >= 0 (got {self.shepard_every})")
        _require(0.0 < self.cfl <= 1.0, f"cfl must lie in (0, 1] (got {self.cfl})")
        _require(self.integrator in INTEGRATORS, f"integrator must be one of {INTEGRATORS} (got {self.integrator!r})")
        if self.dt_fixed is not None:
            _require(math.isfinite(self.dt_fixed) and self.dt_fixed > 0.0, f"dt_fixed must be > 0 (got {self.dt_fixed})")
        _require(self.dt_min > 0.0, f"dt_min must be > 0 (got {self.dt_min})")
        _require(self.dt_min_mode in ("stop", "clamp"), f"dt_min_mode must be 'stop' or 'clamp' (got {self.dt_min_mode!r})")
        lo, hi = self.density_bounds
        _require(0.0 < lo < 1.0 < hi, f"density_bounds must satisfy 0 < low < 1 < high (got {self.density_bounds})")
        _require(self.density_out in ("stop", "exclude"), f"density_out must be 'stop' or 'exclude' (got {self.density_out!r})")
        _require(self.health_every >= 1, f"health_every must be >= 1 (got {self.health_every})")

    @property
    def speed_of_sound(self) -> float:
        """c0 [m/s], set or derived from u_max."""
        return self.c0 if self.c0 is not None else self.c0_factor * self.u_max

    def replace(self, **changes) -> "Physics":
        """A copy with some settings changed (validated again)."""
        return dataclasses.replace(self, **changes)
