r"""Case ``dam-break``: collapse of a water column on a dry floor, 2D.

The experiment of Martin & Moyce (1952): a column of water of width a = 2.25 in (57.15 mm) and
height 2a stands against the back wall of a tank and is released at t = 0. The front of the surge
along the floor, x(t), is compared in the dimensionless form of the paper,

.. math::

    Z = x / a, \qquad T = t \sqrt{2 g / a},

with their measured points Z(T) (Figure 3, n^2 = 2, a = 2.25 in; the file
``pelton_app/data/martin_moyce_1952.csv``, digitised as distributed with PySPH). The tank floor
is 6a long, so the surge reaches no far wall within the compared interval T <= 3. The scheme is
that of :func:`pelton_app.cases.tank.physics` with c0 = 10 sqrt(2 g 2a) and artificial
viscosity 0.02; the column starts at hydrostatic density.

The front is the largest x of a fluid particle that has at least :data:`FRONT_NEIGHBOURS` other
fluid particles within :data:`FRONT_RADIUS` particle spacings (so single droplets or thin jets
shot ahead of the bulk do not count), plus half a spacing: the leading edge of that particle's
volume, which makes Z(0) = 1 exactly (:func:`analysis.metrics.surge_front`). The error is the
mean relative deviation :math:`\mathrm{mean}_k |Z_{SPH}(T_k) / Z_k - 1|` over the measured
points with :math:`T_k \le` :data:`T_MAX`, the SPH front interpolated linearly at the measured
times (:func:`analysis.metrics.relative_deviation_at`).

The experiment's gate took a finite time to open and the liquid wetted a real floor, so a
numerical front, which starts at once and slides freely, runs somewhat ahead of the measured one
at early times; the error therefore does not tend to zero with dp.

References
----------
J. C. Martin, W. J. Moyce (1952). Part IV. An experimental study of the collapse of liquid
columns on a rigid horizontal plane. Phil. Trans. R. Soc. Lond. A 244, 312-324,
doi:10.1098/rsta.1952.0006.
"""

import csv
import math
from importlib import resources

import numpy as np

from pelton_app.cases import tank
from pelton_app.cases.acceptance import Acceptance, count_zero
from pelton_app.cases.case import Prepared, check_number, curve, curve_series, drive
from pelton_app.cases.result import VerifyResult

NAME = "dam-break"
INCH = 0.0254
"""One inch [m]."""
COLUMN_WIDTH_IN = 2.25
"""Column width a of the compared experiment [in]."""
COLUMN_WIDTH = COLUMN_WIDTH_IN * INCH
"""Column width a [m]."""
COLUMN_HEIGHT = 2.0 * COLUMN_WIDTH
"""Column height 2a (n^2 = 2 in the paper) [m]."""
TANK_LENGTH = 6.0 * COLUMN_WIDTH
"""Length of the tank floor [m]."""
T_MAX = 3.0
"""Last dimensionless time compared, T = t sqrt(2 g / a) [-]."""
OUTPUT_DT = 0.05
"""Dimensionless interval at which the front is sampled [-]."""
FRONT_RADIUS = 2.0
"""Neighbour radius of the front detection, in particle spacings [-]."""
FRONT_NEIGHBOURS = 3
"""Neighbours a particle needs to count as part of the front [-]."""
ALPHA = 0.02
"""Artificial viscosity [-] (the SPHERIC dam-break setting of ``pelton bench``, :mod:`pelton_app.bench`)."""
EXTENTS = ((COLUMN_WIDTH, "column width a"),)
"""Lengths [m] that dp must divide into whole particles, with their names."""
DIMS = (2,)
"""Space dimensions of the case."""
DEFAULT_DP = {2: COLUMN_WIDTH / 20}
"""Default particle spacing [m]: H/dp = 40."""
DP_SERIES = {2: (COLUMN_WIDTH / 10, COLUMN_WIDTH / 20, COLUMN_WIDTH / 40)}
"""Spacings of the convergence study [m]: H/dp = 20, 40, 80."""
PHYSICS = {}
"""The case's deviations from :class:`sph.Physics`' defaults: none (the tank takes the engine's
gravity, and its options the walls, c0 and alpha)."""
METRIC = f"mean relative deviation of the surge front x/a from Martin & Moyce (1952) for T = t sqrt(2g/a) <= {T_MAX:g}"
REFERENCE = "Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312, Fig. 3 (n^2 = 2, a = 2.25 in)"
SUMMARY = "collapse of a water column (2D): surge front against Martin & Moyce (1952)"


def measured_front(column_width_in=COLUMN_WIDTH_IN, t_max=math.inf):
    """The measured surge front of Martin & Moyce (1952) for one column width.

    Parameters
    ----------
    column_width_in : float, optional
        Column width a of the series [in]: 2.25 or 1.125.
    t_max : float, optional
        Keep the points with T <= t_max [-].

    Returns
    -------
    T, Z : numpy.ndarray
        Dimensionless time t sqrt(2 g / a) and front position x / a [-].

    Examples
    --------
    >>> T, Z = measured_front(t_max=3.0)
    >>> T.tolist(), Z.tolist()
    ([0.832, 1.219, 1.997, 2.547], [1.217, 1.474, 2.292, 2.995])
    """
    text = resources.files("pelton_app").joinpath("data", "martin_moyce_1952.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    points = [(float(r["T"]), float(r["Z"])) for r in rows if float(r["a_in"]) == column_width_in]
    if not points:
        raise ValueError(f"no Martin & Moyce series for a column width of {column_width_in} in")
    T, Z = np.array(points).T
    keep = T <= t_max
    return T[keep], Z[keep]


COLUMNS = {
    "t_s": "simulated time [s]",
    "T": "dimensionless time T = t sqrt(2 g / a) [-]",
    "Z": "surge front Z = x / a [-]",
    "front_x_m": "surge front x [m]",
}
"""Scalar columns of the time series (one row per write instant), with their units."""


def prepare(dp=None, device="cpu", walls="adami", dim=None, *, alpha=ALPHA, c0_factor=None, physics=None):
    """Check the inputs and build the dam break (:mod:`pelton_app.cases.case` protocol).

    Parameters
    ----------
    dp : float, optional
        Particle spacing [m]; must divide the column width a = 57.15 mm. None takes
        :data:`DEFAULT_DP`.
    device : str, optional
        Warp device, ``"cpu"`` or ``"cuda[:N]"``.
    walls : {"adami", "dbc"}, optional
        Wall condition.
    dim : {2}, optional
        Space dimension (the case is 2D).
    alpha : float, optional
        Artificial viscosity coefficient [-].
    c0_factor : float, optional
        Speed of sound over the expected maximum speed [-]; :class:`sph.Physics`' ``c0_factor``
        if None.
    physics : dict, optional
        Overrides of the scheme's Physics settings, e.g. ``{"shepard_every": 50,
        "density_diffusion": False}`` (:func:`pelton_app.cases.tank.physics_overrides`).

    Returns
    -------
    Prepared
        Runs to T = :data:`T_MAX`, writing every :data:`OUTPUT_DT` in T; rows of
        :data:`COLUMNS`; its summary is that of :func:`run`.

    Raises
    ------
    VerifyInputError
        For an unusable dp, dim, wall condition, device, alpha, c0_factor or physics override.
    """
    from analysis import metrics

    dp, device, walls, dim = tank.check_case_inputs(dp, device, walls, dim, DIMS, DEFAULT_DP, EXTENTS)
    c0_factor = tank.check_c0_factor(c0_factor)
    overrides = tank.physics_overrides(physics)
    alpha = check_number("alpha", alpha, "-", inclusive=True)

    a, g = COLUMN_WIDTH, tank.gravity(dim)
    time_scale = math.sqrt(a / (2.0 * g))  # t = T time_scale
    scheme = tank.physics(walls, math.sqrt(2.0 * g * COLUMN_HEIGHT), c0_factor, alpha, PHYSICS, overrides)
    region_hi = (TANK_LENGTH, COLUMN_HEIGHT)
    scene = tank.tank_scene(dim, dp, region_hi, (0.0, 0.0), (a, COLUMN_HEIGHT), COLUMN_HEIGHT, scheme)

    def sample(solver):
        f = solver.fields()
        x = f.position[f.fluid, :dim]
        front = metrics.surge_front(x, FRONT_RADIUS * dp, FRONT_NEIGHBOURS) + 0.5 * dp
        return {"t_s": solver.time, "T": solver.time / time_scale, "Z": front / a, "front_x_m": front}

    def summarise(solver, series):
        # the column stands at Z = 1 at the release, T = 0
        times = [0.0] + list(series.scalars["T"])
        fronts = [1.0] + list(series.scalars["Z"])
        T_ref, Z_ref = measured_front(COLUMN_WIDTH_IN, T_MAX)
        deviation = metrics.relative_deviation_at(times, fronts, T_ref, Z_ref)
        Z_sph = Z_ref * (1.0 + deviation)
        front = curve(
            "surge_front", "Surge front against Martin & Moyce (1952)", "T = t sqrt(2g/a) [-]", "Z = x/a [-]",
            curve_series("SPH", times, fronts, "line"),
            curve_series("Martin & Moyce (1952), a = 2.25 in", T_ref, Z_ref, "points"),
        )
        return VerifyResult.of_run(
            NAME, METRIC, REFERENCE, float(np.mean(np.abs(deviation))), solver, device, scene.n_fluid + scene.n_boundary,
            extras={
                "dim": dim,
                "walls": walls,
                "dp": dp,
                "fluid_particles": int(scene.n_fluid),
                "removed": solver.removed,
                "penetration_worst": solver.penetration_worst,
                "max_deviation": float(np.max(np.abs(deviation))),
                "front": [{"T": float(t), "Z": float(zs), "Z_measured": float(zm)} for t, zs, zm in zip(T_ref, Z_sph, Z_ref)],
                "curves": [front],
            },
        )

    settings = {"dp": dp, "dim": dim, "walls": walls, "device": device, "alpha": alpha, "c0_factor": c0_factor, "physics": dict(physics or {})}
    return Prepared(NAME, scene, scheme, T_MAX * time_scale, OUTPUT_DT * time_scale, sample, summarise, settings)


def run(dp=None, device="cpu", walls="adami", dim=None, *, alpha=ALPHA, c0_factor=None, physics=None):
    """Run the 2D dam break and compare its surge front with Martin & Moyce (1952).

    Parameters
    ----------
    dp, device, walls, dim, alpha, c0_factor, physics
        As for :func:`prepare`.

    Returns
    -------
    VerifyResult
        ``error`` is the mean relative deviation of x/a [-]; extras ``dim``, ``walls``, ``dp``,
        ``fluid_particles``, ``removed``, ``max_deviation``, ``front``: the compared points,
        each ``{"T", "Z" (SPH), "Z_measured"}`` [-], and ``curves`` (Z(T) with the measured
        points).

    Raises
    ------
    VerifyInputError
        For an unusable input (see :func:`prepare`).
    sph.HealthError
        If the run becomes unstable.
    """
    return drive(prepare(dp, device, walls, dim, alpha=alpha, c0_factor=c0_factor, physics=physics), device)


ERROR_TOLERANCE = 0.20
"""Largest acceptable mean deviation of the surge front from Martin & Moyce (1952) [-]: the
computed front converges to one about 16 % ahead of the measurement (the experiment's gate
opened over a finite time, which the instantaneous release of the simulation does not model)."""


def checks(result, settings):
    """Checks of a finished ``dam-break`` run, beyond its error (:data:`ERROR_TOLERANCE`):
    ``mass``, no particle removed from the closed tank.

    Returns
    -------
    list of pelton_app.cases.acceptance.Check
    """
    return [count_zero("mass", result.get("removed"), "particles removed from the closed tank [-]")]


ACCEPTANCE = Acceptance(ERROR_TOLERANCE, checks)
"""How a finished run is judged (:mod:`pelton_app.stability`)."""
