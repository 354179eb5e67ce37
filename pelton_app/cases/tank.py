r"""What the cases share: the rectangular tank, the checks of their inputs, and a run's physics.

**Physics.** :class:`sph.Physics` is the one source of the scheme's defaults
(:func:`physics_default`); a run's effective physics is those defaults, the case's options
(walls, c0 = ``c0_factor`` u_max, alpha), the case's ``PHYSICS`` deviations and the user's
``physics`` overrides, in that order (:func:`physics`), and is recorded as data
(:func:`effective_physics`). Geometry, buffers and probes take h, c0 and rho0 from it.

**The tank.** The tank cases put water into an open tank whose inner faces bound the region
``[0, L] x [0, T]`` (2D, x-y plane, gravity along -y) or ``[0, L] x [0, W] x [0, T]`` (3D,
gravity along -z). The
wall is ``ceil(2 h / dp)`` particle layers thick, so that the kernel support of a fluid particle
touching the wall lies entirely inside the wall, and the wall surface lies half a spacing
beyond the first layer of boundary particles (:func:`geometry.particles.boundary_particles_box`).

Water starts at hydrostatic density for the Tait equation of state,

.. math::

    \rho = \rho_0 \left(1 + \frac{\rho_0 g (H - z)}{B}\right)^{1/\gamma},
    \qquad B = \frac{c_0^2 \rho_0}{\gamma},

so that a column at rest starts in equilibrium (Monaghan 1994, J. Comput. Phys. 110, 399).
"""

import dataclasses
import math
import re

import numpy as np

from pelton_app.cases.result import VerifyInputError

WALLS = ("adami", "dbc")
"""Wall conditions: Adami et al. (2012) and the thesis's dynamic boundary particles."""
DEVICE_NAME = re.compile(r"cpu|cuda(:\d+)?")
"""The Warp device names a run accepts: ``cpu``, ``cuda`` or ``cuda:N``."""
MIN_CELLS = 4
"""Fewest particles across the smallest water dimension that a case accepts [-]."""


def is_device_name(device):
    """Whether ``device`` is a Warp device name of :data:`DEVICE_NAME` (whether this machine has it aside).

    >>> is_device_name("cuda:1"), is_device_name("gpu")
    (True, False)
    """
    return isinstance(device, str) and DEVICE_NAME.fullmatch(device) is not None


def check_device(device):
    """Validate a Warp device name and return the alias it resolves to.

    Parameters
    ----------
    device : str
        ``"cpu"``, ``"cuda"`` or ``"cuda:N"``.

    Returns
    -------
    alias : str
        Warp's alias of the device, e.g. ``"cpu"`` or ``"cuda:0"``.

    Raises
    ------
    VerifyInputError
        For an unknown name or a CUDA device this machine does not have.
    """
    if not is_device_name(device):
        raise VerifyInputError(f"unknown device {device!r}: use cpu, cuda or cuda:N")
    import warp as wp

    if device.startswith("cuda"):
        count = wp.get_cuda_device_count() if wp.is_cuda_available() else 0
        index = int(device.split(":")[1]) if ":" in device else 0
        if index >= count:
            raise VerifyInputError(f"device {device!r} is not available: this machine has {count} CUDA device(s)")
    return wp.get_device(device).alias



def check_case_inputs(dp, device, walls, dim, dims, default_dp, extents):
    """The checks every case's ``run`` starts with.

    Returns ``(dp, device, walls, dim)`` with dp defaulted per dimension from ``default_dp``
    (a dict dim -> dp [m]) and checked against each ``(extent [m], what)`` of ``extents``.

    Raises
    ------
    VerifyInputError
        Naming the unusable value.
    """
    dim = check_dim(dim, dims)
    dp = default_dp[dim] if dp is None else dp
    for extent, what in extents:
        check_dp(dp, extent, what)
    return dp, check_device(device), check_walls(walls), dim

def check_walls(walls):
    """Validate the wall condition name (see :data:`WALLS`) and return it."""
    if walls not in WALLS:
        raise VerifyInputError(f"unknown wall condition {walls!r}: use {' or '.join(WALLS)}")
    return walls


def physics_default(name):
    """The default of the :class:`sph.Physics` setting ``name``: the one source of the scheme's defaults.

    >>> physics_default("h_over_dp"), physics_default("c0_factor")
    (1.7, 10.0)
    """
    from sph import Physics

    field = {f.name: f for f in dataclasses.fields(Physics)}[name]
    return field.default if field.default is not dataclasses.MISSING else field.default_factory()


def run_physics_setting(settings, name):
    """The :class:`sph.Physics` setting ``name`` of a run from its stored settings: the user's
    override (``physics.NAME`` of a study's run, or ``physics = {NAME: ...}`` of a case's
    settings) or else :func:`physics_default`.

    >>> run_physics_setting({"physics.gamma": 3.0}, "gamma"), run_physics_setting({"physics": {}}, "gamma")
    (3.0, 7.0)
    """
    if f"physics.{name}" in settings:
        return settings[f"physics.{name}"]
    nested = settings.get("physics") or {}
    return nested[name] if name in nested else physics_default(name)


def gravity(dim):
    """Magnitude of the engine's gravity (:class:`sph.Physics` ``gravity = None``), along -y in 2D
    and -z in 3D [m/s^2].

    >>> gravity(2) == gravity(3) == 9.81
    True
    """
    from sph import Physics
    from sph.scheme import Scheme

    return -Scheme.from_physics(Physics(u_max=1.0), dim, 1.0, False, False).gravity[dim - 1]


def check_c0_factor(c0_factor):
    """Validate the speed of sound over the expected maximum speed [-] and return it as a float;
    None takes :class:`sph.Physics`' ``c0_factor`` (Monaghan 1994)."""
    if c0_factor is None:
        return float(physics_default("c0_factor"))
    if isinstance(c0_factor, bool) or not isinstance(c0_factor, (int, float)) or not (math.isfinite(c0_factor) and c0_factor > 0.0):
        raise VerifyInputError(f"c0_factor must be a positive number (got {c0_factor!r})")
    return float(c0_factor)


def check_dim(dim, dims):
    """The space dimension of a case: ``dim`` if the case supports it, its first one if None."""
    if dim is None:
        return dims[0]
    if dim not in dims:
        raise VerifyInputError(f"dim = {dim} is not available for this case: use {' or '.join(map(str, dims))}")
    return int(dim)


def check_dp(dp, extent, what):
    """Validate a particle spacing against a length it must divide into whole layers.

    Parameters
    ----------
    dp : float
        Particle spacing [m].
    extent : float
        A length of the case that must be a whole number of spacings [m].
    what : str
        Name of that length, for the message.

    Returns
    -------
    cells : int
        ``extent / dp``, at least :data:`MIN_CELLS`.

    Raises
    ------
    VerifyInputError
        If dp is not positive, too coarse or does not divide ``extent``; the message proposes the
        two nearest spacings that do.
    """
    if not (isinstance(dp, (int, float)) and math.isfinite(dp) and dp > 0.0):
        raise VerifyInputError(f"dp must be a positive length in metres (got {dp})")
    ratio = extent / dp
    cells = round(ratio)
    if ratio < MIN_CELLS - 1e-9:
        raise VerifyInputError(f"dp = {dp:g} m is too coarse: the {what} ({extent:g} m) needs at least {MIN_CELLS} particles, dp <= {extent / MIN_CELLS:.6g} m")
    if abs(ratio - cells) > 1e-6 * ratio:
        lower, upper = math.floor(ratio), math.ceil(ratio)
        raise VerifyInputError(
            f"dp = {dp:g} m does not divide the {what} ({extent:g} m) into a whole number of particles: "
            f"use e.g. {extent / upper:.6g} m ({upper} across) or {extent / lower:.6g} m ({lower} across)"
        )
    return cells


def wall_layers(h_over_dp):
    """Boundary layers that cover the kernel support 2h: ``ceil(2 h / dp)`` [-].

    Parameters
    ----------
    h_over_dp : float
        Smoothing length over particle spacing of the run's physics [-].
    """
    return math.ceil(2.0 * h_over_dp - 1e-9)


def buffer_layers(h_over_dp):
    """Particle layers an inlet's buffer needs above its plane: the kernel support 2h and four
    layers of clearance [-]."""
    return math.ceil(2.0 * h_over_dp) + 4


def hydrostatic_density(z, depth, c0, rho0, g, gamma):
    """Tait density of water at rest at height ``z`` [m] under a free surface at ``depth`` [m].

    Parameters
    ----------
    z : array_like
        Heights above the floor [m].
    depth : float
        Height of the free surface [m].
    c0 : float
        Speed of sound [m/s].
    rho0, g, gamma : float
        Reference density [kg/m^3], gravity [m/s^2], Tait exponent [-].

    Returns
    -------
    rho : numpy.ndarray
        Density [kg/m^3].

    Examples
    --------
    >>> float(hydrostatic_density(0.0, 0.0, 10.0, 1000.0, 9.81, 7.0))
    1000.0
    """
    stiffness = c0**2 * rho0 / gamma
    return rho0 * (1.0 + rho0 * g * (depth - np.asarray(z, dtype=float)) / stiffness) ** (1.0 / gamma)


def tank_scene(dim, dp, region_hi, fluid_lo, fluid_hi, headroom, physics):
    """A scene with water in the box ``[fluid_lo, fluid_hi]`` at rest in an open tank.

    Parameters
    ----------
    dim : {2, 3}
        Space dimension.
    dp : float
        Particle spacing [m].
    region_hi : sequence of float
        Upper corner of the tank's inner region (lower corner at the origin) [m]; each extent a
        whole number of dp.
    fluid_lo, fluid_hi : sequence of float
        Corners of the water box [m], inside the region, whole numbers of dp from the origin.
    headroom : float
        Height of the domain above the tank walls [m]; particles leaving the domain are removed.
    physics : sph.Physics
        The run's scheme: its h sets the wall's layers, its rho0, c0 and gamma (and the engine's
        gravity) the water's hydrostatic density.

    Returns
    -------
    sph.Scene
        Water (hydrostatic density, surface at ``fluid_hi[-1]``) and the body ``"tank"``.
    """
    from geometry.particles import boundary_particles_box, fill_box
    from sph import Scene

    layers = wall_layers(physics.h_over_dp)
    walls = boundary_particles_box(np.zeros(dim), region_hi, dp, layers, open_top=True)
    water = fill_box(fluid_lo, fluid_hi, dp)
    margin = (layers + 2) * dp
    domain_lo = np.full(dim, -margin)
    domain_hi = np.asarray(region_hi, dtype=float) + margin
    domain_hi[-1] = region_hi[-1] + headroom
    scene = Scene(dim=dim, dp=dp, domain_lo=tuple(domain_lo), domain_hi=tuple(domain_hi))
    rho = hydrostatic_density(water.positions[:, -1], fluid_hi[-1], physics.speed_of_sound, physics.rho0, gravity(dim), physics.gamma)
    scene.add_fluid(water.positions, volumes=water.volumes, densities=rho)
    scene.add_body("tank", walls.positions, walls.normals, walls.volumes, track_force=False)
    return scene


PHYSICS_OWN_KEYS = {"walls": "walls", "c0": "c0_factor", "u_max": "c0_factor", "c0_factor": "c0_factor"}
"""Physics fields a case sets from its own options, with the option to use instead."""
PHYSICS_FIXED_KEYS = {"gravity": "the case's set-up and reference fix gravity (none on the jets and buckets, the engine's on the tanks)"}
"""Physics fields no case lets a user change, with the reason: every case's reference assumes them."""


def physics_overrides(overrides):
    """Validate Physics field overrides given as plain (TOML/JSON) values and convert them.

    Parameters
    ----------
    overrides : dict or None
        Physics field name -> value. ``density_diffusion`` takes ``false``/``0`` (off, the
        thesis's scheme), ``true`` (delta = 0.1, Fourtakas form), a number (delta, Fourtakas
        form) or a table ``{delta, form}``; ``riemann`` takes ``false`` (off, the default),
        ``true`` (the limiter of Zhang et al. 2017, eta = 3), a number (eta; ``inf`` for none)
        or a table ``{limiter, wall, wall_limiter, wall_limiter_where}``; ``shifting`` takes ``false``, ``true`` (the particle
        shifting of Sun et al. 2017) or a table ``{tensile, exponent, surface, bulk}``;
        ``viscosity`` takes a table ``{nu, sps}``, the laminar
        viscosity (:class:`sph.LaminarViscosity`) in place of the case's artificial one (whose
        ``alpha`` is the case's own option); ``density_bounds`` takes a list. The fields a case
        sets from its own options (:data:`PHYSICS_OWN_KEYS`) and those its set-up fixes
        (:data:`PHYSICS_FIXED_KEYS`) are refused.

    Returns
    -------
    dict
        Keyword arguments for :meth:`sph.Physics.replace`.

    Raises
    ------
    VerifyInputError
        For an unknown field, a field the case owns or a value of the wrong kind.

    Examples
    --------
    >>> physics_overrides({"shepard_every": 50, "density_diffusion": False})
    {'shepard_every': 50, 'density_diffusion': None}
    """
    from sph import Physics

    if overrides is None:
        return {}
    if not isinstance(overrides, dict):
        raise VerifyInputError(f"physics must be a table of Physics settings (got {overrides!r})")
    fields = {f.name for f in dataclasses.fields(Physics)}
    converted = {}
    for key, value in overrides.items():
        if key in PHYSICS_OWN_KEYS:
            raise VerifyInputError(f"physics.{key} is set by the case: use {PHYSICS_OWN_KEYS[key]} instead")
        if key in PHYSICS_FIXED_KEYS:
            raise VerifyInputError(f"physics.{key} cannot be overridden: {PHYSICS_FIXED_KEYS[key]}")
        if key not in fields:
            raise VerifyInputError(f"unknown physics setting physics.{key}: known ones are {', '.join(sorted(fields - set(PHYSICS_OWN_KEYS) - set(PHYSICS_FIXED_KEYS)))}")
        converted[key] = _physics_value(key, value)
    return converted


def _physics_value(key, value):
    """The :class:`sph.Physics` value of field ``key`` from its plain (TOML/JSON) form."""
    from sph import DensityDiffusion, ParticleShifting, RiemannSolver

    if key == "density_diffusion" and value == 0 and not isinstance(value, bool):
        return None  # delta = 0: off
    if key == "density_diffusion":
        return _switched_setting(key, value, DensityDiffusion, "delta")
    if key == "riemann":
        return _switched_setting(key, value, RiemannSolver, "limiter")
    if key == "shifting":
        return _switched_setting(key, value, ParticleShifting, None)
    if key == "viscosity":
        return _laminar_viscosity(value)
    if key == "density_bounds" and isinstance(value, list):
        return tuple(value)
    return value


def _switched_setting(key, value, kind, number_field):
    """A setting that is off or a settings table (``density_diffusion``, ``riemann``,
    ``shifting``) from a bool (false: None, off; true: ``kind``'s defaults), a number (its
    ``number_field``, where it has one) or a table of ``kind``'s fields."""
    if value is False:
        return None
    from sph import SettingsError

    table = "{" + ", ".join(f.name for f in dataclasses.fields(kind)) + "}"

    try:
        if value is True:
            return kind()
        if isinstance(value, (int, float)) and not isinstance(value, bool) and number_field is not None:
            return kind(**{number_field: float(value)})
        if isinstance(value, dict):
            return kind(**value)
    except TypeError:
        raise VerifyInputError(f"physics.{key} takes the keys {table[1:-1]} (got {sorted(value)})") from None
    except SettingsError as exc:
        raise VerifyInputError(f"physics.{key}: {exc}") from None
    number = f", a {number_field}" if number_field is not None else ""
    raise VerifyInputError(f"physics.{key} must be false, true{number} or a table {table} (got {value!r})")


def _laminar_viscosity(value):
    """The ``viscosity`` setting: a table ``{nu, sps}`` of :class:`sph.LaminarViscosity`."""
    from sph import LaminarViscosity, SettingsError

    if not isinstance(value, dict):
        raise VerifyInputError(f"physics.viscosity must be a table {{nu, sps}} of the laminar viscosity: the artificial viscosity is set by alpha (got {value!r})")
    try:
        return LaminarViscosity(**value)
    except TypeError:
        raise VerifyInputError(f"physics.viscosity takes the keys nu, sps (got {sorted(value)})") from None
    except SettingsError as exc:
        raise VerifyInputError(f"physics.viscosity: {exc}") from None


def physics(walls, u_max, c0_factor, alpha, case=None, overrides=None):
    """The effective scheme of a run: :class:`sph.Physics`' defaults, the case's options, the
    case's deviations, the user's overrides, in that order.

    The defaults (Wendland kernel, h = 1.7 dp, Tait water, delta-SPH of Fourtakas et al. 2019
    with delta = 0.1, CFL 0.2) are :class:`sph.Physics`' own; the case's options set the wall
    condition, the speed of sound c0 = ``c0_factor`` ``u_max`` and the Monaghan artificial
    viscosity ``alpha``; ``case`` is the case's ``PHYSICS`` mapping (its deviations from the
    defaults, as data in the plain form of a case file's ``[physics]`` table, e.g.
    ``"riemann": True``) and ``overrides`` the output of :func:`physics_overrides`.

    Raises
    ------
    VerifyInputError
        If the settings are impossible (the message of :class:`sph.SettingsError`).

    Examples
    --------
    >>> p = physics("adami", 40.0, 10.0, 0.1, {"gravity": (0.0, 0.0, 0.0)}, {"shepard_every": 50})
    >>> p.speed_of_sound, p.gravity, p.shepard_every, p.h_over_dp
    (400.0, (0.0, 0.0, 0.0), 50, 1.7)
    """
    from sph import ArtificialViscosity, Physics, SettingsError

    try:
        deviations = {key: _physics_value(key, value) for key, value in (case or {}).items()}
        return Physics(u_max=u_max, c0_factor=c0_factor, viscosity=ArtificialViscosity(alpha), walls=walls).replace(**deviations).replace(**(overrides or {}))
    except SettingsError as exc:
        raise VerifyInputError(str(exc)) from None


def effective_physics(physics, dim):
    """A run's :class:`sph.Physics` as plain TOML/JSON data, every setting filled in.

    The speed of sound ``c0`` and ``gravity`` are written as the engine resolves them
    (``c0_factor`` ``u_max`` where c0 is unset; the engine's gravity of the dimension where
    gravity is unset); the viscosity and the density diffusion are tables with their ``kind``;
    tuples become lists, and settings that stay unset (None: no ``dt_fixed``, no density
    diffusion, no Riemann solver) are left out.

    Parameters
    ----------
    physics : sph.Physics
        The run's scheme.
    dim : {2, 3}
        The run's space dimension.

    Returns
    -------
    dict

    Examples
    --------
    >>> from sph import Physics
    >>> data = effective_physics(Physics(u_max=2.0), 2)
    >>> data["c0"], data["gravity"], data["viscosity"], data["density_diffusion"]["kind"]
    (20.0, [0.0, -9.81, 0.0], {'kind': 'ArtificialViscosity', 'alpha': 0.01}, 'DensityDiffusion')
    """
    from sph.scheme import Scheme

    def plain(value):
        if dataclasses.is_dataclass(value):
            table = {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
            return {"kind": type(value).__name__, **{k: v for k, v in table.items() if v is not None}}
        return list(value) if isinstance(value, tuple) else value

    data = {f.name: plain(getattr(physics, f.name)) for f in dataclasses.fields(physics)}
    data["c0"] = float(physics.speed_of_sound)
    data["gravity"] = list(Scheme.from_physics(physics, dim, 1.0, False, False).gravity)
    return {name: value for name, value in data.items() if value is not None}
