r"""The stability matrix: every run of a study either gives a sound answer or stops and says why.

Each stored run of a study (a record of :mod:`pelton_app.study`) is put in one of five classes:

* **within tolerance** -- it finished, its case's reference is met (the case's own error is at
  most the tolerance of :data:`TOLERANCES`) and every check below passes;
* **stopped** -- the engine stopped it with a named cause (:class:`sph.HealthError`: non-finite
  values, time-step collapse, density out of its band, a body or inlet particle leaving the
  domain, no free inlet slot, wall penetration), with the time, step and place (:class:`Stop`);
* **flagged** -- it finished with a wrong answer, and said so itself: the case's result names
  the cause in its ``warnings`` (e.g. jet-plate's near-wall pressure check, which DBC walls
  fail: their repulsion gap keeps the water off the wall); a named cause, as a stop is;
* **silent failure** -- it finished, but the answer is wrong or non-physical: a check failed
  (:class:`Check`): the case's own error above tolerance or not finite, mass not conserved,
  pressure outside physical bounds, particles inside walls, or a case-specific balance;
* **error** -- it did not run to a verdict for a reason that is not the scheme's (bad settings,
  a worker that died): not part of the stability question, listed so that nothing goes missing.

The checks are computed from what a case's ``run`` already returns (the record's ``result``),
so they need no re-run. Per case (:data:`TOLERANCES`):

``jet-plate`` (:mod:`pelton_app.verify.jet_plate`)
    * ``error`` <= 0.15: the mean deviation of the stagnation pressure from Bernoulli over the
      case's window. The engine's own error is 0.118 at d/dp = 10 (the coarsest resolution of
      the matrix) and 0.03-0.05 at d/dp = 20-80 (README); the thesis's best DualSPHysics v2 run
      reached 0.085 and DualSPHysics 5.4 0.08-0.11 at d/dp = 20: an answer further than 15 %
      from Bernoulli is not one an engineer could use at any resolution of the matrix;
    * ``force``: the window-mean plate force within 10 % of the momentum flux rho Q U0 (a jet
      turned through 90 degrees delivers exactly rho Q U0; measured 1.04 at d/dp = 10 and
      1.007 at 80);
    * ``mass``: fluid created by the inlet, (fluid at the end + removed - fluid at the start)
      particle masses, against rho0 Q t_end, within one lattice layer of the cross-section
      (the inlet creates whole layers); particles that vanish uncounted or an inlet that stops
      delivering show up here;
    * ``pressure``: the probe and axis-wall pressures at every write instant within
      +-2 p_h, where p_h is the water hammer of the jet's flat front on a rigid plate for the
      Tait fluid (:func:`tait_water_hammer`; Joukowsky's rho0 c0 U0 for c0 >> U0): the contact
      is one-dimensional until relief arrives from the jet's edges, which only lowers the
      pressure, so nothing in the flow can compress the water further, nor stretch it further
      on the rebound from the free surface (which inverts the wave). The discrete impact of a
      lattice front overshoots p_h (the artificial viscosity alpha = 0.1 is far below the
      alpha ~ 1 that captures a shock without ringing): with Adami walls 0.88, 1.41, 1.49 and
      1.39 p_h at d/dp = 10, 20, 40, 80 (c0/U0 = 10), at most 1.55 p_h over the 2D stability
      matrix; the check flags a pressure beyond twice the physical bound (the "p >> rho c0 U"
      of a non-physical run; DBC wall particles reach 2.0-2.5 p_h);
    * ``penetration``: no fluid particle below the plate surface at tU/L = 2 (the thesis's
      count; the engine's health check stops a run only for fluid a spacing deep in a wall).

``hydrostatic`` (:mod:`pelton_app.verify.hydrostatic`)
    * ``error`` <= 0.05: relative L2 pressure error against rho0 g (H - z); measured 0.011
      (Adami) and 0.047 (DBC) at H/dp = 20, the coarsest of the case's series;
    * ``at rest``: fluid speed at the end <= 0.05 sqrt(g H) (DBC particles drift at 2-3 cm/s,
      0.015 sqrt(g H); a speed above 5 % of the gravity wave speed is a spurious flow);
    * ``mass``: no particle removed from the closed tank; ``penetration``: none through a wall.

``dam-break`` (:mod:`pelton_app.verify.dam_break`)
    * ``error`` <= 0.20: mean deviation of the surge front from Martin & Moyce (1952); the
      computed front converges to one 16 % ahead of the measurement (the experiment's gate
      opened over a finite time; README), measured 0.05-0.13 at H/dp = 20-80;
    * ``mass``: no particle removed from the closed tank.

``bucket-static`` (:mod:`pelton_app.verify.bucket_static`)
    * ``error`` <= 0.10 in 3D: the RMS deviation of Cp = p / (rho U0^2) from Klemetsen's six taps.
      The taps rise from 0.105 to 0.419 over the bucket (mean 0.27): an error above 0.1, a third
      of that rise, no longer tells the pressure's trend (measured 0.094-0.098 at d_j/dp = 9-12;
      the issue's goal is 0.03). The 2D section is not the measured bucket (its film stays as
      thick as the jet, :mod:`pelton_app.verify.bucket_static`): there the checks judge the run;
    * ``force``: the window-mean force along the jet within 10 % of the momentum theory
      M (1 - cos beta) with the measured outflow beta (measured 0.93-1.05);
    * ``outflow``: in 3D within 10 degrees of the observed 142.4 (three times the observation's
      +-3; Fluent, CFX and DualSPHysics lie within 3.4 of it); in 2D a main outflow found in the
      exit gate, turned by 0-180 degrees;
    * ``pressure``: the largest window-mean centreline wall pressure at most 1.2 times the jet's
      stagnation pressure, the bound of a steady flow (Bernoulli); the case warns beyond it
      (:func:`pelton_app.verify.bucket_static.stagnation_warnings`: DBC's repulsion).

``bucket-rotating`` (:mod:`pelton_app.verify.bucket_rotating`)
    * ``error``: at 0 < phi < 1 the relative deviation of the efficiency from Euler's
      2 (1 - cos beta) phi (1 - phi) with the measured relative outflow beta, <= 0.15: Euler
      keeps the whole relative speed (w2 = w1), and the friction factor k = w2 / w1 of
      0.8-0.98 that the textbooks take (Dixon & Hall 2014, ch. 9) lowers 1 - k cos beta by up to
      7 % at beta = 110-120 degrees; measured 0.04-0.09 on the 2D section at d_j/dp = 10 and
      0.01-0.06 at 20. Held still (phi = 0) the error is that of the torque against the momentum
      theory R M (1 - cos beta), <= 0.10 as for the plate force; at runaway (phi >= 1) no water
      is caught and the error is undefined: the checks judge the run;
    * ``efficiency`` in [-0.05, 4 phi (1 - phi)]: no bucket turns the relative flow further than
      back on itself (beta = 180 degrees), and a bucket under a jet takes no power from the
      runner; at runaway (phi >= 1) at most 0.05: no power is taken from the jet, but a turning
      3D bucket may brake (its outer half moves faster than the jet and meets it with its back:
      measured eta = -0.23 at phi = 1, the runner's runaway lying below phi = 1);
    * ``torque balance``: the momentum-balance torque of the control volume within 5 % of the
      body torque (measured within 1.7 % over the 2D curves; at runaway, where the torque is
      near zero, relative to R rho Q Vj);
    * the case's ``warnings`` (:func:`pelton_app.verify.bucket_rotating.torque_warnings`):
      a film so thin that the water leaves at less than 0.6 of its relative speed, or a single
      3D bucket, whose passage catches the water its neighbours would shadow.

Every case: a result that reports ``penetration_worst`` (the engine's count of fluid found
inside walls under a ``penetration_allowance``, :attr:`sph.Solver.penetration_worst`) must
report 0 (``inside walls``): an allowance lets such a run finish, and a finished run with water
inside its walls is what this matrix calls a silent failure. Likewise a result that reports
``density_excluded_fraction`` (fluid removed for leaving the density band, ``density_out =
"exclude"``) must keep it within :data:`pelton_app.verify.result.EXCLUDED_TOLERANCE`
(``excluded``); past it the result carries its own warning.

A case without an entry cannot be classified (:class:`StabilityInputError`).

References
----------
N. Joukowsky (1900). Über den hydraulischen Stoss in Wasserleitungsröhren. Mém. Acad. Imp. Sci.
St.-Pétersbourg 9(5). R. H. Cole (1948). Underwater Explosions. Princeton, ch. 2 (Tait equation).
J. C. Martin, W. J. Moyce (1952). Part IV. An experimental study of the collapse of liquid
columns on a rigid horizontal plane. Phil. Trans. R. Soc. Lond. A 244, 312-324.
S. L. Dixon, C. A. Hall (2014). Fluid Mechanics and Thermodynamics of Turbomachinery, 7th ed.
Butterworth-Heinemann, ch. 9.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from pelton_app.verify.result import EXCLUDED_TOLERANCE

WITHIN = "within tolerance"
STOPPED = "stopped"
FLAGGED = "flagged"
SILENT = "silent failure"
ERROR = "error"
CLASSES = (WITHIN, STOPPED, FLAGGED, SILENT, ERROR)
"""The classes, in the order of the tables."""
CSV_FILE = "stability.csv"
MD_FILE = "stability.md"
PNG_FILE = "stability.png"
HTML_FILE = "stability.html"
COLOURS = {WITHIN: "tab:green", STOPPED: "tab:orange", FLAGGED: "tab:purple", SILENT: "tab:red", ERROR: "tab:gray"}
"""Colour of each class in the picture."""
PRESSURE_MARGIN = 2.0
"""Allowed overshoot of the water hammer p_h (see the module docstring) [-]."""
BUCKET_CP_RMS = 0.10
"""Largest RMS error of the 3D static bucket's Cp at Klemetsen's taps [-] (see the module docstring)."""
OUTFLOW_TOLERANCE = 10.0
"""Largest deviation of the 3D static bucket's outflow angle from the observed 142.4 degrees [deg]."""
TORQUE_BALANCE = 0.05
"""Largest relative difference of the body and momentum-balance torques of a bucket run [-]."""

_STOP = re.compile(
    r"^HealthError: run stopped: (?P<cause>.+?) at t = (?P<time>\S+) s \(step (?P<step>\d+)\)"
    r"(?: at particle (?P<particle>-?\d+) x = \((?P<position>[^)]*)\) m)?(?:; (?P<details>.*))?$",
    re.DOTALL,
)
"""The message of :class:`sph.HealthError` as :func:`pelton_app.study.execute_run` stores it."""


class StabilityInputError(ValueError):
    """A study that cannot be classified (a case without tolerances); the message names it."""


@dataclass(frozen=True)
class Check:
    """One check of a finished run.

    Parameters
    ----------
    name : str
        Short name (``error``, ``force``, ``mass``, ``pressure``, ``penetration``, ``at rest``).
    value : float or None
        What was measured (units in ``what``); None where the result holds nothing to check.
    limit : str
        The bound, in words with its number (``"<= 0.15"``).
    passed : bool
        Whether the bound holds.
    what : str
        What the value is, with its unit.
    """

    name: str
    value: float | None
    limit: str
    passed: bool
    what: str

    def line(self):
        """``name = value (limit)``."""
        shown = "n/a" if self.value is None else f"{self.value:.4g}"
        return f"{self.name} = {shown} ({self.limit})"


@dataclass(frozen=True)
class Stop:
    """Where and why the engine stopped a run (parsed from the stored :class:`sph.HealthError`).

    Parameters
    ----------
    code : str
        Short name of the cause: ``nan``, ``dt-collapse``, ``density``, ``left-domain``,
        ``capacity`` or ``penetration``.
    cause : str
        The engine's words for it.
    time_s : float
        Simulated time [s].
    step : int
        Time step.
    particle : int or None
        Original index of the first offending particle.
    position : tuple of float or None
        Its position [m].
    details : str
        The engine's details (counts, the density ratio, the stable dt).
    """

    code: str
    cause: str
    time_s: float
    step: int
    particle: int | None = None
    position: tuple | None = None
    details: str = ""

    def line(self):
        """``code at t = ... s (step n) at x = (...) m: details``."""
        where = "" if self.position is None else f" at x = ({', '.join(f'{v:.3g}' for v in self.position)}) m"
        return f"{self.code} at t = {self.time_s:.4g} s (step {self.step}){where}" + (f": {self.details}" if self.details else "")


@dataclass
class Verdict:
    """The class of one run and why.

    Parameters
    ----------
    status : str
        One of :data:`CLASSES`.
    reason : str
        One line: the failed checks, the stop or the error.
    checks : list of Check
        Checks of a finished run (empty otherwise).
    stop : Stop or None
        The engine's stop, for ``stopped`` runs.
    """

    status: str
    reason: str
    checks: list = field(default_factory=list)
    stop: Stop | None = None


@dataclass(frozen=True)
class CaseTolerance:
    """What a case's finished run must satisfy.

    Parameters
    ----------
    error : float or callable
        Largest acceptable value of the case's own error [-] (see the module docstring), or
        ``error(result) -> float or None`` where it depends on the operating point (None: the
        error is undefined there and the checks judge the run).
    checks : callable
        ``checks(result, settings) -> list of Check``: the case's further checks.
    warnings : callable, optional
        ``warnings(result) -> list of str``: the case's own diagnosis of a result it cannot vouch
        for, recomputed from the stored result for results written before the case reported
        ``warnings`` itself.
    """

    error: object
    checks: object
    warnings: object = None


def stop_codes():
    """The engine's cause texts -> short codes (from :data:`sph.health.CAUSES`)."""
    from sph.health import CAUSES, CODE_DENSITY, CODE_PENETRATION
    from sph.inlets import CODE_CAPACITY
    from sph.integrator import CODE_DT_COLLAPSE, CODE_DT_FORCED
    from sph.neighbours import CODE_BODY_LEFT, CODE_NONFINITE

    names = {int(CODE_NONFINITE): "nan", int(CODE_DT_COLLAPSE): "dt-collapse", int(CODE_DENSITY): "density",
             int(CODE_BODY_LEFT): "left-domain", int(CODE_CAPACITY): "capacity", int(CODE_PENETRATION): "penetration",
             int(CODE_DT_FORCED): "dt-forced"}
    return {text: names[code] for code, text in CAUSES.items()}


def parse_stop(cause):
    """The :class:`Stop` of a stored failure cause, or None if it is not a health stop.

    >>> parse_stop("HealthError: run stopped: fluid penetrated a wall at t = 0.0031 s (step 412)"
    ...            " at particle 17 x = (0.1, -0.002, 0) m; 3 particle(s) affected").line()
    'penetration at t = 0.0031 s (step 412) at x = (0.1, -0.002, 0) m: 3 particle(s) affected'
    >>> parse_stop("VerifyInputError: dp = 0.3 m does not divide d") is None
    True
    """
    match = _STOP.match(cause or "")
    if match is None:
        return None
    codes = stop_codes()
    text = match["cause"]
    position = tuple(float(v) for v in match["position"].split(",")) if match["position"] else None
    particle = int(match["particle"]) if match["particle"] is not None else None
    return Stop(codes.get(text, "other"), text, float(match["time"]), int(match["step"]), particle, position, match["details"] or "")


def tait_water_hammer(c0_over_u, gamma=7.0):
    r"""Pressure behind the shock of a Tait fluid column of speed U stopped by a rigid wall.

    Mass and momentum across a shock running at s into the oncoming fluid (at rest behind it),
    with r = rho / rho0: :math:`\rho_0 (U + s) = \rho s` and :math:`p = \rho s U`, so
    :math:`p = \rho_0 U^2 r / (r - 1)`, equated with the Tait equation
    :math:`p = (\rho_0 c_0^2 / \gamma)(r^\gamma - 1)` (Cole 1948). For c0 >> U it tends to
    Joukowsky's :math:`\rho_0 c_0 U` (plus :math:`\rho_0 U^2 (\gamma + 1) / 4`).

    Parameters
    ----------
    c0_over_u : float
        Speed of sound over the impact speed, c0 / U [-].
    gamma : float, optional
        Tait exponent [-].

    Returns
    -------
    float
        p_h / (rho0 U^2) [-].

    Examples
    --------
    >>> round(tait_water_hammer(1000.0) - 1000.0, 1)
    2.0
    >>> round(tait_water_hammer(10.0), 2)
    11.99
    """
    from scipy.optimize import brentq

    k2 = c0_over_u**2 / gamma

    def residual(excess):  # excess = r - 1 > 0
        r = 1.0 + excess
        return k2 * (r**gamma - 1.0) * excess - r

    excess = brentq(residual, 1e-12, 10.0, xtol=1e-14)
    return (1.0 + excess) / excess


def _number(value):
    """A finite float, or None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def _count_zero(name, value, what):
    """A check that a count is zero."""
    count = _number(value)
    return Check(name, count, "= 0", count == 0, what)


def jet_plate_checks(result, settings):
    """Checks of a finished ``jet-plate`` run (see the module docstring)."""
    from pelton_app.verify import jet_plate, tank
    from sph.inlets import volume_flow

    checks = []
    force = _number(result.get("force_ratio"))
    checks.append(Check("force", force, "within 10 % of 1", force is not None and abs(force - 1.0) <= 0.10, "window-mean plate force / rho Q U0 [-]"))

    dim, dp = int(result["dim"]), float(result["dp"])
    speed = float(settings.get("jet_speed", jet_plate.SPEED))
    duration = float(settings.get("t_end", jet_plate.T_END)) * jet_plate.GAP / speed
    scene, inlet, _ = jet_plate.jet_scene(dim, dp, duration, speed)
    site_mass = tank.RHO0 * float(scene.fluid_volumes[0])
    created = (int(result["fluid_particles"]) + int(result["removed"]) - scene.n_fluid) * site_mass
    inflow = tank.RHO0 * volume_flow(inlet.profile, inlet.diameter, dim) * duration
    layer = tank.RHO0 * volume_flow(inlet.profile, inlet.diameter, dim) * dp / max(inlet.profile.v)
    imbalance = float((created - inflow) / inflow)
    checks.append(Check("mass", imbalance, f"|.| <= {layer / inflow:.3g} (one layer)", abs(created - inflow) <= layer * (1.0 + 1e-9),
                        "(fluid created by the inlet - rho0 Q t) / (rho0 Q t) [-]"))

    gamma = float(settings.get("physics.gamma", tank.GAMMA))
    hammer = tait_water_hammer(float(result["c0_over_U0"]), gamma)
    series = result.get("stagnation", {})
    readings = [v for name in ("p_rhoU2", "p_wall_rhoU2") for v in series.get(name, []) if _number(v) is not None]
    worst = max(readings, key=abs) / hammer if readings else None
    checks.append(Check("pressure", worst, f"|.| <= {PRESSURE_MARGIN:g}", worst is not None and abs(worst) <= PRESSURE_MARGIN,
                        "largest |p| on the axis (probe and wall) / Tait water hammer p_h [-]"))
    checks.append(_count_zero("penetration", result.get("penetrating"), "fluid particles below the plate surface at tU/L = 2 [-]"))
    return checks


def hydrostatic_checks(result, settings):
    """Checks of a finished ``hydrostatic`` run (see the module docstring)."""
    from pelton_app.verify import hydrostatic, tank

    speed = _number(result.get("max_speed_m_s"))
    bound = 0.05 * math.sqrt(tank.GRAVITY * hydrostatic.DEPTH)
    return [
        Check("at rest", speed, f"<= {bound:.3g} m/s", speed is not None and speed <= bound, "largest fluid speed at the end [m/s]"),
        _count_zero("mass", result.get("removed"), "particles removed from the closed tank [-]"),
        _count_zero("penetration", result.get("penetrating"), "fluid particles beyond a wall [-]"),
    ]


def dam_break_checks(result, settings):
    """Checks of a finished ``dam-break`` run (see the module docstring)."""
    return [_count_zero("mass", result.get("removed"), "particles removed from the closed tank [-]")]


def jet_plate_warnings(result):
    """Jet-plate's near-wall pressure check on a stored result (:func:`pelton_app.verify.jet_plate.near_wall_warnings`)."""
    from pelton_app.verify.jet_plate import near_wall_warnings

    if "mean_ratio" not in result:
        return []
    probe, wall = _number(result.get("mean_ratio")), _number(result.get("wall_mean_ratio"))
    return near_wall_warnings(math.nan if probe is None else probe, math.nan if wall is None else wall)


def bucket_rotating_error_limit(result):
    """Tolerance of ``bucket-rotating``'s error at its operating point (see the module docstring)."""
    phi = float(result["phi"])
    if phi >= 1.0:
        return None
    return 0.10 if phi == 0.0 else 0.15


def bucket_rotating_checks(result, settings):
    """Checks of a finished ``bucket-rotating`` run (see the module docstring)."""
    phi = float(result["phi"])
    eta = _number(result.get("efficiency"))
    if phi < 1.0:
        bound = 4.0 * phi * (1.0 - phi)
        difference = _number(result.get("torque_balance_difference"))
        return [
            Check("efficiency", eta, f"in [-0.05, {max(bound, 0.05):.3g}]", eta is not None and -0.05 <= eta <= max(bound, 0.05),
                  "hydraulic efficiency T omega / (rho Q Vj^3 / 2) [-]; at most Euler's 4 phi (1 - phi) of a 180-degree turn"),
            Check("torque balance", difference, f"|.| <= {TORQUE_BALANCE:g}", difference is not None and abs(difference) <= TORQUE_BALANCE,
                  "(momentum-balance torque - body torque) / body torque [-]"),
        ]
    # runaway: the torque is near zero, so the two torques are compared on the jet's scale
    body, balance = _number(result.get("torque_body_nm")), _number(result.get("torque_balance_nm"))
    scale = float(result["pitch_diameter_m"]) * float(result["jet_power_w"]) / float(result["jet_speed_m_s"]) ** 2  # R rho Q Vj
    gap = None if body is None or balance is None else (balance - body) / scale
    return [
        Check("efficiency", eta, "<= 0.05", eta is not None and eta <= 0.05,
              "hydraulic efficiency [-] at runaway: no power taken from the jet (a turning bucket's outer half overtakes the jet and brakes)"),
        Check("torque balance", gap, f"|.| <= {TORQUE_BALANCE:g}", gap is not None and abs(gap) <= TORQUE_BALANCE,
              "(momentum-balance torque - body torque) / (R M), M = rho Q Vj the jet's momentum flux [-]"),
    ]


def bucket_static_error_limit(result):
    """Tolerance of ``bucket-static``'s error: 3D only (see the module docstring)."""
    return BUCKET_CP_RMS if int(result["dim"]) == 3 else None


def outflow_check(beta, dim):
    """The static bucket's outflow angle: in 3D within :data:`OUTFLOW_TOLERANCE` of the observed
    142.4 degrees, in 2D (the section is not the measured bucket) a main outflow turned by 0-180 degrees."""
    from pelton_app.verify.bucket_static import MEASURED_OUTFLOW

    if dim == 3:
        deviation = None if beta is None else beta - MEASURED_OUTFLOW[0]
        return Check("outflow", deviation, f"|.| <= {OUTFLOW_TOLERANCE:g} deg", deviation is not None and abs(deviation) <= OUTFLOW_TOLERANCE,
                     "outflow angle - the observed 142.4 deg [deg]")
    return Check("outflow", beta, "in (0, 180]", beta is not None and 0.0 < beta <= 180.0, "deflection of the main outflow from the jet [deg]")


def bucket_static_checks(result, settings):
    """Checks of a finished ``bucket-static`` run (see the module docstring)."""
    from pelton_app.verify.bucket_static import STAGNATION_MARGIN

    force, beta = _number(result.get("force_ratio")), _number(result.get("outflow_angle_deg"))
    cp_max, bound = _number(result.get("cp_max")), float(result["cp_stagnation"])
    return [
        Check("force", force, "within 10 % of 1", force is not None and abs(force - 1.0) <= 0.10, "window-mean force along the jet / M (1 - cos beta) [-]"),
        outflow_check(beta, int(result["dim"])),
        Check("pressure", None if cp_max is None else cp_max / bound, f"<= {STAGNATION_MARGIN:g}", cp_max is not None and cp_max <= STAGNATION_MARGIN * bound,
              "largest window-mean centreline wall pressure / the jet's stagnation pressure [-]"),
    ]


def case_warnings(result):
    """The warnings a case stored with its result (none before it reported them)."""
    return list(result.get("warnings", []))


TOLERANCES = {
    "jet-plate": CaseTolerance(0.15, jet_plate_checks, jet_plate_warnings),
    "bucket-static": CaseTolerance(bucket_static_error_limit, bucket_static_checks, case_warnings),
    "bucket-rotating": CaseTolerance(bucket_rotating_error_limit, bucket_rotating_checks, case_warnings),
    "hydrostatic": CaseTolerance(0.05, hydrostatic_checks),
    "dam-break": CaseTolerance(0.20, dam_break_checks),
}
"""Case name -> its tolerance and checks (justified in the module docstring)."""


def tolerance(case):
    """The :class:`CaseTolerance` of ``case``; :class:`StabilityInputError` naming the known ones."""
    try:
        return TOLERANCES[case]
    except KeyError:
        raise StabilityInputError(f"case {case!r} has no stability tolerance: known cases are {', '.join(TOLERANCES)}") from None


def classify(record):
    """The :class:`Verdict` of one stored run of a study.

    Parameters
    ----------
    record : dict
        A line of the study's ``runs.jsonl``: ``case``, ``settings``, ``status`` and
        ``result`` (finished) or ``cause`` (failed).

    Returns
    -------
    Verdict

    Raises
    ------
    StabilityInputError
        If the record's case has no entry in :data:`TOLERANCES`.
    """
    case = tolerance(record["case"])
    if record["status"] != "ok":
        cause = record.get("cause", "")
        stop = parse_stop(cause)
        if stop is None:
            return Verdict(ERROR, cause.splitlines()[0] if cause else "failed without a cause")
        return Verdict(STOPPED, stop.line(), stop=stop)
    result, settings = record["result"], record.get("settings", {})
    error = _number(result.get("error"))
    limit = case.error(result) if callable(case.error) else case.error
    checks = [] if limit is None else [Check("error", error, f"<= {limit:g}", error is not None and error <= limit, f"the case's error: {result.get('metric', '')} [-]")]
    checks += case.checks(result, settings)
    if "penetration_worst" in result:
        checks.append(_count_zero("inside walls", result["penetration_worst"], "most fluid particles inside walls at one health check, under a penetration allowance [-]"))
    if "density_excluded_fraction" in result:
        share = _number(result["density_excluded_fraction"])
        checks.append(Check("excluded", share, f"<= {EXCLUDED_TOLERANCE:g}", share is not None and share <= EXCLUDED_TOLERANCE,
                            "fluid particles removed for leaving the density band / all the run's fluid particles [-]"))
    failed = [c for c in checks if not c.passed]
    warnings = result.get("warnings")
    if warnings is None:
        warnings = case.warnings(result) if case.warnings is not None else []
    if failed and warnings:
        return Verdict(FLAGGED, "; ".join(warnings), checks)
    if failed:
        return Verdict(SILENT, "; ".join(c.line() for c in failed), checks)
    if limit is None:
        return Verdict(WITHIN, f"{len(checks)} checks passed (the error is not judged at this point)", checks)
    return Verdict(WITHIN, f"error = {error:.4g} (<= {limit:g}), {len(checks) - 1} checks passed", checks)


def varied(settings, fixed):
    """The settings of a run that differ from the study's fixed ones, as ``name=value`` text
    (``"base"`` for the base run).

    >>> varied({"dp": 0.01, "alpha": 0.0}, {"dp": 0.01, "alpha": 0.1})
    'alpha=0.0'
    """
    text = [f"{name}={value}" for name, value in settings.items() if fixed.get(name, object()) != value]
    return ", ".join(text) if text else "base"


def classify_study(sweep, out):
    """Classify every stored run of ``sweep`` in ``out``, in sweep order.

    Returns
    -------
    list of dict
        One row per stored run: ``key``, ``varied``, ``class``, ``reason``, the settings, the
        contract numbers (``error``, ``wall_s``, ``elapsed_s``, ``steps``, ``particles``), each
        check's value under ``check.NAME``, and the stop's ``stop_code``, ``stop_time_s``,
        ``stop_step``, ``stop_position_m``, ``stop_details``.
    """
    from pelton_app.study import ResultStore

    tolerance(sweep.case)
    records = ResultStore(out).load()
    rows = []
    for run in sweep.runs:
        record = records.get(run.key)
        if record is None:
            continue
        verdict = classify(record)
        result = record.get("result", {})
        row = {"key": run.key, "varied": varied(run.settings, sweep.fixed), "class": verdict.status, "reason": verdict.reason}
        row.update(run.settings)
        row.update({"error": result.get("error"), "wall_s": result.get("wall_s"), "elapsed_s": record.get("elapsed_s"), "steps": result.get("steps"), "particles": result.get("particles")})
        row.update({f"check.{c.name}": c.value for c in verdict.checks})
        if verdict.stop is not None:
            s = verdict.stop
            row.update(stop_code=s.code, stop_time_s=s.time_s, stop_step=s.step, stop_position_m=None if s.position is None else " ".join(f"{v:.4g}" for v in s.position), stop_details=s.details)
        rows.append(row)
    return rows


def counts(rows):
    """Runs per class, in :data:`CLASSES` order."""
    return {name: sum(r["class"] == name for r in rows) for name in CLASSES}


def run_time(row):
    """A classified run's time [s]: its ``wall_s``, else the worker's ``elapsed_s`` (None if neither)."""
    wall = _number(row.get("wall_s"))
    return wall if wall is not None else _number(row.get("elapsed_s"))


def shown_rows(rows):
    """The classified rows as the tables show them: ``varied``, ``class``, ``error``, ``steps``,
    ``run_time`` (text, "—" where missing) and ``reason``."""
    def text(value, form):
        return "—" if value is None else format(value, form)

    return [{"varied": r["varied"], "class": r["class"], "reason": r["reason"], "error": text(_number(r.get("error")), ".4f"),
             "steps": r.get("steps") or "—", "run_time": text(run_time(r), ".1f")} for r in rows]


def write_tables(sweep, rows, out):
    """Write ``stability.csv`` and ``stability.md`` (counts, then one line per run) to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lead = ["key", "varied", "class", "reason"]
    settings = list(sweep.fixed) + [n for n in sweep.swept if n not in sweep.fixed]
    numbers = ["error", "wall_s", "elapsed_s", "steps", "particles"]
    extra = sorted({k for r in rows for k in r if k.startswith("check.")})
    stop = ["stop_code", "stop_time_s", "stop_step", "stop_position_m", "stop_details"]
    with (out / CSV_FILE).open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=lead + settings + numbers + extra + stop, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    tally = counts(rows)
    lines = [f"# Stability matrix: {sweep.name} ({sweep.case})", "", sweep.description, "",
             "| class | runs |", "| --- | --- |", *[f"| {name} | {tally[name]} |" for name in CLASSES], "",
             "| varied (about the base) | class | error | steps | run time [s] | why |", "| --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['varied']} | {r['class']} | {r['error']} | {r['steps']} | {r['run_time']} | {r['reason']} |" for r in shown_rows(rows)]
    (out / MD_FILE).write_text("\n".join(lines) + "\n")


def plot_classes(sweep, rows, path):
    """Picture of the parameter space coloured by class: one panel per varied setting.

    Each panel holds the runs that differ from the base only in that setting, the base runs in
    every panel: x is the setting's value, y the case's error (log scale, the tolerance dashed);
    stopped runs and runs with no error sit on a band at the top, stopped ones labelled with
    their cause. The study's ``group`` setting (e.g. the wall condition), crossed with the
    others, is told apart by the marker.

    Parameters
    ----------
    sweep : pelton_app.study.Sweep
        The study.
    rows : list of dict
        Rows of :func:`classify_study`.
    path : path-like
        PNG file to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    group = sweep.group
    factors = [n for n in sweep.swept if n != group] or list(sweep.swept)
    value = lambda row, name: str(row.get(name) if row.get(name) is not None else _default(sweep.case, name))
    base = {n: str(sweep.fixed[n]) if n in sweep.fixed else str(_default(sweep.case, n)) for n in factors}
    panels, shared = {n: [] for n in factors}, []
    for r in rows:
        changed = [n for n in factors if value(r, n) != base[n]]
        (panels[changed[0]] if changed else shared).append(r)
    names = [n for n in factors if panels[n]] or factors[:1]
    groups = sorted({value(r, group) for r in rows}) if group else []
    markers = dict(zip(groups, "osD^v<>"))
    fig, axes = plt.subplots(1, len(names), figsize=(2.4 * len(names) + 1.2, 3.8), layout="constrained", squeeze=False, sharey=True)
    finite = [r["error"] for r in rows if _number(r.get("error")) is not None and r["error"] > 0]
    limit = tolerance(sweep.case).error
    limit = None if callable(limit) else limit  # a tolerance that depends on the operating point is not drawn
    top = max(finite + ([limit] if limit is not None else []) + [1e-3]) * 2.5
    for ax, name in zip(axes[0], names):
        points = panels[name] + shared
        labels = sorted({value(r, name) for r in points}, key=_sort_key)
        for r in points:
            x = labels.index(value(r, name)) + (0.16 * (groups.index(value(r, group)) - 0.5 * (len(groups) - 1)) if group else 0.0)
            error = _number(r.get("error"))
            y = error if error is not None and error > 0 else top
            ax.semilogy(x, y, markers.get(value(r, group), "o") if group else "o", color=COLOURS[r["class"]], markersize=7, ls="")
            if r["class"] == STOPPED:
                lift = -10 - 9 * (groups.index(value(r, group)) if group else 0)
                ax.annotate(r.get("stop_code", ""), (x, y), textcoords="offset points", xytext=(0, lift), ha="center", fontsize="x-small")
        if limit is not None:
            ax.axhline(limit, color="k", lw=0.8, ls="--")
        ax.axhline(top, color="0.6", lw=6, alpha=0.25)
        ax.set_xticks(range(len(labels)), labels, rotation=30, fontsize="small")
        ax.set_xlim(-0.6, len(labels) - 0.4)
        ax.set_title(name, fontsize="small")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("error [-]; top band: stopped or no answer")
    handles = [plt.Line2D([], [], marker="o", ls="", color=COLOURS[c], label=f"{c} ({n})") for c, n in counts(rows).items() if n]
    handles += [plt.Line2D([], [], marker=markers[g], ls="", color="k", label=f"{group} = {g}") for g in groups]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small")
    fig.suptitle(f"{sweep.name}: {sweep.case}, {len(rows)} runs, one setting at a time about the base"
                 + (" (dashed: tolerance)" if limit is not None else " (tolerance by operating point)"), fontsize="medium")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _default(case, name):
    """The default of a case option that a run does not set (``physics.*``: the case's scheme)."""
    import inspect

    from pelton_app.verify import CASES

    parameter = inspect.signature(CASES[case].run).parameters.get(name.split(".")[0])
    if "." in name or parameter is None or parameter.default is inspect.Parameter.empty:
        return "default"
    return parameter.default


def _sort_key(label):
    """Numbers in numeric order, then text."""
    try:
        return (0, float(label), "")
    except ValueError:
        return (1, 0.0, label)


def write_outputs(sweep, out):
    """Classify the stored runs of ``sweep`` in ``out`` and write the CSV, Markdown, PNG and HTML report.

    Returns
    -------
    list of dict
        The rows (:func:`classify_study`).
    """
    from reports.html import write_stability_report

    rows = classify_study(sweep, out)
    write_tables(sweep, rows, out)
    plot_classes(sweep, rows, Path(out) / PNG_FILE)
    total = sum(run_time(r) or 0.0 for r in rows)
    write_stability_report(sweep.name, sweep.case, sweep.description, counts(rows), shown_rows(rows), total, Path(out) / PNG_FILE, Path(out) / HTML_FILE)
    return rows
