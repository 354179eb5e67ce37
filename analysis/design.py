r"""Preliminary design of a Pelton turbine from head, flow, number of jets and grid frequency.

The procedure, each step a function below:

1. jet velocity :math:`V_j = C_v\sqrt{2gH}` and jet diameter from the flow per jet;
2. peripheral velocity factor of best efficiency :math:`\varphi_{opt} = C_v/2` (ideal theory,
   :mod:`analysis.turbine`), hence the bucket speed :math:`u = \varphi_{opt}\sqrt{2gH}` and the
   hydraulic efficiency, power and torque;
3. a *reference* speed from experience: the per-jet specific speed that built Pelton units reach
   at this head (de Siervo & Lugaresi 1978), and the pitch diameter :math:`D_{ref}` that would run
   at :math:`\varphi_{opt}` at that speed;
4. the pole pairs: of the synchronous speeds :math:`60f/p` that keep the jet ratio
   :math:`D/d_j` within its upper limit, the one at which the runner of diameter :math:`D_{ref}`
   runs with :math:`\varphi` closest to :math:`\varphi_{opt}`;
5. the pitch diameter is then trimmed so that the runner runs at exactly :math:`\varphi_{opt}` at
   the chosen synchronous speed (the runner is made to suit the generator);
6. bucket width (3.1 :math:`d_j`, the bucket of the founding thesis) and number of buckets
   (Tygun's rule), runaway speed and specific speeds.

The design is *infeasible* when even the fastest synchronous speed (one pole pair) gives a jet
ratio above the upper limit: the jets are then too small for any directly coupled generator.
A jet ratio below the lower limit is allowed with a warning.
"""

import dataclasses
import math

import fluids
import numpy as np
from scipy.constants import convert_temperature

from analysis import turbine, water

JET_RATIO_LIMITS = (8.0, 30.0)
r"""Range of the jet ratio :math:`D/d_j` [-] outside which a design is flagged.

Textbook designs centre on :math:`D/d_j \approx 12` (Bansal, *A Textbook of Fluid Mechanics and
Hydraulic Machines*, Laxmi Publications, ch. 18, "jet ratio"); the limits around it are this
project's engineering choice, as no single source gives them. Below 8 a bucket 3.1 :math:`d_j`
wide spans more than 0.39 :math:`D` and neighbouring buckets crowd the jet; above 30 the runner
is large and slow for its jet, and disc friction and windage grow against the power. Above the
upper limit at one pole pair the design is refused; below the lower limit it is warned.
"""

BUCKET_WIDTH_RATIO = 3.1
r"""Bucket inner width over jet diameter, :math:`B/d_j` [-].

The bucket of the founding thesis (Furnes 2013, ch. 6, after Klemetsen 2010) is 3.1 :math:`d_j`
wide.
"""

JETS_RANGE = (1, 6)
"""Numbers of jets a Pelton runner is built with, horizontal (1-2) to vertical (up to 6) [-]."""

GRID_FREQUENCIES_HZ = (50.0, 60.0)
"""Grid frequencies a synchronous generator is designed for [Hz]."""

DEFAULT_CV = 0.97
"""Default nozzle velocity coefficient [-], inside the 0.92-0.98 the thesis quotes (§3.1)."""

DEFAULT_BETA_DEG = 165.0
"""Default bucket exit angle [deg], the typical value the thesis quotes (§3.1)."""

DEFAULT_TEMPERATURE_C = 20.0
"""Default water temperature [degC]."""

HEAD_BOUNDS_M = (1.0, 10000.0)
"""Net heads a design is computed for [m]: outside them the input is refused, not warned. Ten
kilometres is past any relief on Earth; below a metre the jet carries no useful energy."""

FLOW_BOUNDS_M3_S = (1e-5, 1e5)
"""Total flows a design is computed for [m^3/s]: 0.01 L/s to a large river's flood."""

PELTON_NQ_PER_JET = (1.66, 8.3)
r"""Range of the specific speed per jet :math:`n_q = n\sqrt{Q/z}/H^{3/4}` (rpm, m^3/s, m) of
Pelton turbines [-]: :math:`0.005 \le n_{QE} \le 0.025` per jet with
:math:`n_{QE} = n\sqrt{Q}/(gH)^{3/4}` (n in 1/s; ESHA, *Guide on how to develop a small
hydropower plant*, 2004, ch. 6), times :math:`60\,g^{3/4} = 332.6`. A site whose design lands
outside it is a Francis, crossflow or Turgo site (above) rather than a Pelton one."""

PELTON_HEAD_MAX_M = 2000.0
"""Head above which a design is warned [m]: the highest built Pelton head is 1883 m (Bieudron,
Switzerland, 1998)."""

JET_DIAMETER_MAX_M = 0.6
"""Jet diameter above which a design is warned [m]: built Pelton nozzles stay below about
0.6 m; a larger jet asks for more units or another turbine type."""


class DesignError(ValueError):
    """A design request that cannot be met; the message names the failing input or constraint."""


class DesignInputError(DesignError):
    """An input outside its physical or admissible range."""


class InfeasibleDesignError(DesignError):
    """Inputs that are each valid but admit no Pelton design together."""


@dataclasses.dataclass(frozen=True)
class PeltonDesign:
    """Result of :func:`preliminary_design`, in SI units (speeds in rpm).

    Every field is a plain Python number (or a tuple of strings for ``warnings``), so
    ``dataclasses.asdict`` gives a JSON-ready dictionary.
    """

    head_m: float
    flow_m3_s: float
    jets: int
    frequency_hz: float
    cv: float
    beta_deg: float
    temperature_c: float
    density_kg_m3: float
    kinematic_viscosity_m2_s: float
    jet_velocity_m_s: float
    jet_diameter_m: float
    jet_reynolds: float
    phi: float
    bucket_speed_m_s: float
    speed_target_rpm: float
    pole_pairs: int
    speed_rpm: float
    pitch_diameter_m: float
    jet_ratio: float
    bucket_width_m: float
    n_buckets: int
    efficiency_hydraulic: float
    hydraulic_power_w: float
    power_w: float
    torque_nm: float
    runaway_speed_rpm: float
    specific_speed: float
    specific_speed_per_jet: float
    specific_speed_dimensionless: float
    specific_speed_nq_per_jet: float
    warnings: tuple[str, ...]


def _require_positive(name, value, unit):
    """Return value as float or raise DesignInputError if it is not a positive finite number."""
    x = float(value)
    if not math.isfinite(x) or x <= 0.0:
        raise DesignInputError(f"{name} must be a positive number ({unit}), got {value}")
    return x


def experience_specific_speed(head):
    r"""Per-jet specific speed that built Pelton units reach at a head (statistical correlation).

    .. math:: n_{s,jet} = 85.49\, H^{-0.243} \qquad [\mathrm{rpm,\,kW,\,m}]

    Parameters
    ----------
    head : float or array_like
        Net head [m].

    Returns
    -------
    n_s : float or numpy.ndarray
        Specific speed per jet, :math:`n\sqrt{P_{jet}}/H^{5/4}` [rpm kW^0.5 m^-1.25].

    References
    ----------
    .. [1] de Siervo, F., Lugaresi, A. (1978). Modern trends in selecting and designing Pelton
       turbines. *Water Power & Dam Construction* 30(12); as given by Penche, C. (1998),
       *Layman's guidebook on how to develop a small hydro site*, ESHA, ch. 6.

    Examples
    --------
    >>> round(float(experience_specific_speed(500.0)), 3)
    18.883
    """
    return 85.49 * np.asarray(head, dtype=float) ** -0.243


def speed_for_specific_speed(n_s, power_w, head):
    r"""Rotational speed at which a machine of a power reaches a specific speed (inverse of n_s).

    .. math:: n = \frac{n_s H^{5/4}}{\sqrt{P / 1\,\mathrm{kW}}}

    Parameters
    ----------
    n_s : float or array_like
        Specific speed [rpm kW^0.5 m^-1.25].
    power_w : float or array_like
        Shaft power [W].
    head : float or array_like
        Net head [m].

    Returns
    -------
    n : float or numpy.ndarray
        Rotational speed [rpm].

    References
    ----------
    .. [1] Penche (1998), ch. 6 (definition of :math:`n_s`).

    Examples
    --------
    >>> round(float(speed_for_specific_speed(75.0, 1e6, 100.0)), 6)
    750.0
    """
    return np.asarray(n_s, dtype=float) * np.asarray(head, dtype=float) ** 1.25 / np.sqrt(
        np.asarray(power_w, dtype=float) / 1e3
    )


def number_of_buckets(pitch_diameter, d_j):
    r"""Number of buckets by Tygun's empirical rule, rounded up.

    .. math:: z_b = \left\lceil 15 + \frac{D}{2 d_j} \right\rceil

    Parameters
    ----------
    pitch_diameter : float
        Pitch diameter [m].
    d_j : float
        Jet diameter [m].

    Returns
    -------
    z_b : int
        Number of buckets [-].

    References
    ----------
    .. [1] Tygun's formula, as given by Bansal, R. K., *A Textbook of Fluid Mechanics and
       Hydraulic Machines*, Laxmi Publications, ch. 18 (design of Pelton wheel); the seed thesis
       quotes 18-26 buckets for built runners (Furnes 2013, §3.1).

    Examples
    --------
    >>> number_of_buckets(1.2, 0.1)
    21
    """
    return math.ceil(15.0 + pitch_diameter / (2.0 * d_j))


def choose_pole_pairs(frequency, speed_target_rpm, u, d_j, head, cv, max_jet_ratio=JET_RATIO_LIMITS[1]):
    r"""Pole pairs whose synchronous speed puts a reference runner closest to :math:`\varphi_{opt}`.

    The reference runner has the pitch diameter that runs at :math:`\varphi_{opt}` at the target
    speed; at a synchronous speed :math:`n_p = 60 f / p` it runs at
    :math:`\varphi_p = \varphi_{opt}\, n_p / n_{target}`. Only the pole pairs whose own
    :math:`\varphi_{opt}` runner keeps :math:`D/d_j \le` ``max_jet_ratio`` are candidates.

    Parameters
    ----------
    frequency : float
        Grid frequency [Hz].
    speed_target_rpm : float
        Target (experience) speed [rpm].
    u : float
        Bucket speed at the optimum [m/s].
    d_j : float
        Jet diameter [m].
    head : float
        Net head [m].
    cv : float
        Nozzle velocity coefficient [-].
    max_jet_ratio : float, optional
        Upper limit of :math:`D/d_j` [-].

    Returns
    -------
    pole_pairs : int
        Chosen number of pole pairs [-].

    Raises
    ------
    InfeasibleDesignError
        If one pole pair already needs :math:`D/d_j` above ``max_jet_ratio``.

    References
    ----------
    .. [1] Furnes (2013), eqs. 3.1.5-3.1.6 (optimum :math:`\varphi`);
       ``fluids.speed_synchronous`` (synchronous speed).

    Examples
    --------
    >>> choose_pole_pairs(50.0, 856.7, 48.03, 0.0892, 500.0, 0.97)
    4
    """
    phi_opt = turbine.optimum_speed_ratio(cv)
    pole_pairs = np.arange(1, math.ceil(60.0 * frequency / speed_target_rpm) + 2)
    speeds = turbine.synchronous_speed(frequency, pole_pairs)
    jet_ratios = turbine.pitch_diameter(u, speeds) / d_j
    admissible = jet_ratios <= max_jet_ratio
    if not admissible[0]:
        raise InfeasibleDesignError(
            f"jet ratio D/d_j <= {max_jet_ratio:g} cannot be met at {frequency:g} Hz: even 1 pole pair "
            f"({speeds[0]:.0f} rpm) needs D/d_j = {jet_ratios[0]:.1f}; use fewer jets or a "
            "speed-increasing gearbox"
        )
    d_ref = turbine.pitch_diameter(u, speed_target_rpm)
    phi = turbine.speed_ratio(turbine.peripheral_speed(d_ref, speeds), head)
    miss = np.where(admissible, np.abs(phi - phi_opt), np.inf)
    return int(pole_pairs[np.argmin(miss)])


def preliminary_design(
    head,
    flow,
    jets=1,
    frequency=50.0,
    cv=DEFAULT_CV,
    beta_deg=DEFAULT_BETA_DEG,
    temperature_c=DEFAULT_TEMPERATURE_C,
):
    r"""Preliminary design of a Pelton turbine (see the module docstring for the procedure).

    Parameters
    ----------
    head : float
        Net head at the nozzles [m].
    flow : float
        Total flow of all jets [m^3/s].
    jets : int, optional
        Number of jets, 1-6 [-].
    frequency : float, optional
        Grid frequency, 50 or 60 [Hz].
    cv : float, optional
        Nozzle velocity coefficient, 0 < Cv <= 1 [-].
    beta_deg : float, optional
        Bucket exit angle, 0 < beta <= 180 [deg].
    temperature_c : float, optional
        Water temperature [degC].

    Returns
    -------
    PeltonDesign
        The design; ``warnings`` lists the checks it does not pass.

    Raises
    ------
    DesignInputError
        For an input outside its range (the message names it).
    InfeasibleDesignError
        When no synchronous speed keeps the jet ratio below its upper limit.
    analysis.water.WaterStateError
        When the temperature does not give liquid water.

    References
    ----------
    .. [1] Furnes (2013), §3.1 (Euler theory); de Siervo & Lugaresi (1978) (reference speed);
       Tygun's rule (buckets).

    Examples
    --------
    >>> d = preliminary_design(500.0, 1.2, jets=2, frequency=50.0)
    >>> d.pole_pairs, d.speed_rpm, d.n_buckets
    (4, 750.0, 22)
    >>> round(d.pitch_diameter_m, 4), round(d.jet_diameter_m, 4), round(d.efficiency_hydraulic, 4)
    (1.2231, 0.0892, 0.9249)
    """
    head = _require_positive("head", head, "m")
    flow = _require_positive("flow", flow, "m^3/s")
    for name, value, (low, high), unit in (("head", head, HEAD_BOUNDS_M, "m"), ("flow", flow, FLOW_BOUNDS_M3_S, "m^3/s")):
        if not low <= value <= high:
            raise DesignInputError(f"{name} must lie between {low:g} and {high:g} {unit}, got {value:g}")
    try:
        whole = float(jets).is_integer()
    except (TypeError, ValueError):
        whole = False
    if not whole or not JETS_RANGE[0] <= jets <= JETS_RANGE[1]:
        raise DesignInputError(f"jets must be an integer from {JETS_RANGE[0]} to {JETS_RANGE[1]}, got {jets}")
    jets = int(jets)
    if float(frequency) not in GRID_FREQUENCIES_HZ:
        raise DesignInputError(f"frequency must be 50 or 60 Hz, got {frequency}")
    frequency = float(frequency)
    cv = _require_positive("cv", cv, "velocity coefficient")
    if cv > 1.0:
        raise DesignInputError(f"cv must not exceed 1 (a nozzle cannot beat the spouting velocity), got {cv}")
    beta_deg = _require_positive("beta", beta_deg, "deg")
    if beta_deg > 180.0:
        raise DesignInputError(f"beta must not exceed 180 deg (full reversal), got {beta_deg}")

    temperature_k = convert_temperature(temperature_c, "Celsius", "Kelvin")
    rho = water.density(temperature_k)
    nu = water.kinematic_viscosity(temperature_k)

    v_j = float(turbine.jet_velocity(head, cv))
    d_j = float(turbine.jet_diameter(flow / jets, v_j))
    phi = float(turbine.optimum_speed_ratio(cv))
    u = phi * float(turbine.spouting_velocity(head))
    eta = float(turbine.hydraulic_efficiency(phi, cv, beta_deg))
    p_h = float(turbine.hydraulic_power(flow, head, rho))

    speed_target = float(speed_for_specific_speed(experience_specific_speed(head), eta * p_h / jets, head))
    pole_pairs = choose_pole_pairs(frequency, speed_target, u, d_j, head, cv)
    speed = float(turbine.synchronous_speed(frequency, pole_pairs))
    diameter = float(turbine.pitch_diameter(u, speed))
    jet_ratio = diameter / d_j

    warnings = []
    if jet_ratio < JET_RATIO_LIMITS[0]:
        warnings.append(
            f"jet ratio D/d_j = {jet_ratio:.1f} is below {JET_RATIO_LIMITS[0]:g}: buckets crowd the jet; "
            "consider a slower generator (more pole pairs)"
        )

    n_q = float(turbine.flow_specific_speed(speed, flow / jets, head))
    if not PELTON_NQ_PER_JET[0] <= n_q <= PELTON_NQ_PER_JET[1]:
        side = "above" if n_q > PELTON_NQ_PER_JET[1] else "below"
        warnings.append(f"no Pelton site: the specific speed per jet n_q = {n_q:.2f} lies {side} the Pelton range "
                        f"{PELTON_NQ_PER_JET[0]:g}-{PELTON_NQ_PER_JET[1]:g} (ESHA 2004); "
                        + ("a Francis, Turgo or crossflow turbine suits this head and flow" if side == "above" else "the flow is small for the head"))
    if d_j > JET_DIAMETER_MAX_M:
        warnings.append(f"jet diameter {d_j:.2f} m is past built Pelton jets (below about {JET_DIAMETER_MAX_M:g} m): "
                        "no Pelton site for one unit; split the flow over more units or choose another turbine type")
    if head > PELTON_HEAD_MAX_M:
        warnings.append(f"head {head:g} m is above the highest built Pelton head (1883 m, Bieudron)")

    power = float(turbine.runner_power(flow, v_j, u, beta_deg, rho))
    return PeltonDesign(
        head_m=head,
        flow_m3_s=flow,
        jets=jets,
        frequency_hz=frequency,
        cv=cv,
        beta_deg=beta_deg,
        temperature_c=float(temperature_c),
        density_kg_m3=float(rho),
        kinematic_viscosity_m2_s=float(nu),
        jet_velocity_m_s=v_j,
        jet_diameter_m=d_j,
        jet_reynolds=float(fluids.Reynolds(V=v_j, D=d_j, nu=nu)),
        phi=phi,
        bucket_speed_m_s=u,
        speed_target_rpm=speed_target,
        pole_pairs=pole_pairs,
        speed_rpm=speed,
        pitch_diameter_m=diameter,
        jet_ratio=jet_ratio,
        bucket_width_m=BUCKET_WIDTH_RATIO * d_j,
        n_buckets=number_of_buckets(diameter, d_j),
        efficiency_hydraulic=eta,
        hydraulic_power_w=p_h,
        power_w=power,
        torque_nm=float(turbine.runner_torque(flow, diameter, v_j, u, beta_deg, rho)),
        runaway_speed_rpm=float(turbine.runaway_speed(v_j, diameter)),
        specific_speed=float(turbine.power_specific_speed(speed, power, head)),
        specific_speed_per_jet=float(turbine.power_specific_speed(speed, power / jets, head)),
        specific_speed_dimensionless=float(turbine.dimensionless_specific_speed(speed, power, head, rho)),
        specific_speed_nq_per_jet=float(turbine.flow_specific_speed(speed, flow / jets, head)),
        warnings=tuple(warnings),
    )


def performance_curve(design, n_points=101):
    r"""Efficiency, power and torque of a designed runner against :math:`\varphi`, from stall to runaway.

    The runner (pitch diameter, jets, flow, head) is held fixed and its speed varied, so
    :math:`\varphi` runs from 0 to :math:`C_v` (where :math:`u = V_j`).

    Parameters
    ----------
    design : PeltonDesign
        A design from :func:`preliminary_design`.
    n_points : int, optional
        Number of points of the curve [-].

    Returns
    -------
    dict of str to numpy.ndarray
        ``phi`` [-], ``speed_rpm`` [rpm], ``efficiency_hydraulic`` [-], ``power_w`` [W],
        ``torque_nm`` [N m].

    References
    ----------
    .. [1] Furnes (2013), eqs. 3.1.4, 3.1.6, 3.1.16.

    Examples
    --------
    >>> curve = performance_curve(preliminary_design(500.0, 1.2, jets=2), n_points=5)
    >>> curve["phi"].round(4)
    array([0.    , 0.2425, 0.485 , 0.7275, 0.97  ])
    >>> curve["efficiency_hydraulic"].round(4)
    array([0.    , 0.6937, 0.9249, 0.6937, 0.    ])
    """
    phi = np.linspace(0.0, design.cv, n_points)
    u = phi * turbine.spouting_velocity(design.head_m)
    v_j, beta, rho = design.jet_velocity_m_s, design.beta_deg, design.density_kg_m3
    return {
        "phi": phi,
        "speed_rpm": turbine.rotational_speed(u, design.pitch_diameter_m),
        "efficiency_hydraulic": turbine.hydraulic_efficiency(phi, design.cv, beta),
        "power_w": turbine.runner_power(design.flow_m3_s, v_j, u, beta, rho),
        "torque_nm": turbine.runner_torque(design.flow_m3_s, design.pitch_diameter_m, v_j, u, beta, rho),
    }
