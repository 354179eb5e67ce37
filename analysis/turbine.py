r"""Euler turbine theory of the Pelton wheel, vectorised over NumPy arrays.

The equations follow Furnes (2013), *Flow in Pelton turbines*, MSc thesis NTNU, §3.1, which takes
them from White, *Fluid Mechanics* (7th ed., McGraw-Hill 2011, §11.6). Numbers such as "eq. 3.1.4"
refer to the thesis. They are re-derived here from the steady angular-momentum balance on the
runner, with three corrections to the printed text:

* eq. 3.1.1 is printed as the torque *on the fluid*, :math:`\rho Q (r_2 V_{t2} - r_1 V_{t1})`
  (White's pump convention); the torque delivered *to the runner* of a turbine is its negative,
  :math:`\rho Q (r_1 V_{t1} - r_2 V_{t2})`, which is what :func:`euler_torque` returns;
* eq. 3.1.12 prints the jet area as :math:`\pi d_j / 4`; it is :math:`\pi d_j^2 / 4`;
* §3.1.6 writes the best angular speed as :math:`\omega = \eta V_j / D_r`; from
  :math:`u = \omega D_r / 2 = V_j / 2` it is :math:`\omega = V_j / D_r`.

Symbols: head :math:`H`, flow :math:`Q`, jet velocity :math:`V_j`, bucket (pitch-circle) speed
:math:`u`, peripheral velocity factor :math:`\varphi = u / \sqrt{2 g H}`, bucket exit angle
:math:`\beta` (the angle through which the relative flow is turned, 180 deg for a full reversal),
pitch diameter :math:`D`. The relative velocity keeps its magnitude through the bucket (no bucket
friction), so these are the ideal values that measured machines approach from below.
"""

import fluids
import numpy as np
from fluids.constants import g as STANDARD_GRAVITY

RPM_TO_RAD_S = 2.0 * np.pi / 60.0
"""Angular speed of one revolution per minute [rad/s]."""


def spouting_velocity(head, g=STANDARD_GRAVITY):
    r"""Velocity of a loss-free free jet under a head, :math:`\sqrt{2 g H}` (Torricelli).

    Parameters
    ----------
    head : float or array_like
        Net head at the nozzle [m].
    g : float, optional
        Gravitational acceleration [m/s^2]; standard gravity by default.

    Returns
    -------
    velocity : float or numpy.ndarray
        Spouting velocity [m/s].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.3; White (2011), §11.6.

    Examples
    --------
    >>> round(float(spouting_velocity(500.0)), 3)
    99.029
    """
    return np.sqrt(2.0 * g * np.asarray(head, dtype=float))


def jet_velocity(head, cv=1.0, g=STANDARD_GRAVITY):
    r"""Jet velocity leaving the nozzle.

    .. math:: V_j = C_v \sqrt{2 g H}

    Parameters
    ----------
    head : float or array_like
        Net head at the nozzle [m].
    cv : float or array_like, optional
        Nozzle velocity coefficient [-], 0.92-0.98 in practice; 1 is loss-free.
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    v_j : float or numpy.ndarray
        Jet velocity [m/s].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.3.

    Examples
    --------
    >>> round(float(jet_velocity(500.0, cv=0.97)), 3)
    96.058
    """
    return cv * spouting_velocity(head, g)


def jet_diameter(flow_per_jet, v_j):
    r"""Diameter of a round jet carrying a flow at a velocity (continuity).

    .. math:: d_j = \sqrt{\frac{4 Q_{jet}}{\pi V_j}}

    Parameters
    ----------
    flow_per_jet : float or array_like
        Volume flow of one jet [m^3/s].
    v_j : float or array_like
        Jet velocity [m/s].

    Returns
    -------
    d_j : float or numpy.ndarray
        Jet diameter [m].

    References
    ----------
    .. [1] Furnes (2013), §3.1, jet area :math:`A = \pi d_j^2 / 4` (eq. 3.1.12 corrected).

    Examples
    --------
    >>> round(float(jet_diameter(0.6, 96.058)), 5)
    0.08918
    """
    return np.sqrt(4.0 * np.asarray(flow_per_jet, dtype=float) / (np.pi * np.asarray(v_j, dtype=float)))


def peripheral_speed(diameter, speed_rpm):
    r"""Speed of a point on a circle of a diameter turning at a rotational speed.

    .. math:: u = \frac{\pi D n}{60} = \omega \frac{D}{2}

    Parameters
    ----------
    diameter : float or array_like
        Circle (pitch) diameter [m].
    speed_rpm : float or array_like
        Rotational speed [rpm].

    Returns
    -------
    u : float or numpy.ndarray
        Peripheral speed [m/s].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.5 (:math:`u = 2 \pi n r`).

    Examples
    --------
    >>> round(float(peripheral_speed(1.0, 600.0)), 4)
    31.4159
    """
    return np.asarray(diameter, dtype=float) * np.asarray(speed_rpm, dtype=float) * RPM_TO_RAD_S / 2.0


def rotational_speed(u, diameter):
    r"""Rotational speed at which a circle of a diameter moves with a peripheral speed.

    .. math:: n = \frac{60\, u}{\pi D}

    Parameters
    ----------
    u : float or array_like
        Peripheral speed [m/s].
    diameter : float or array_like
        Circle (pitch) diameter [m].

    Returns
    -------
    n : float or numpy.ndarray
        Rotational speed [rpm].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.5 solved for the speed.

    Examples
    --------
    >>> round(float(rotational_speed(31.4159265, 1.0)), 6)
    600.0
    """
    return np.asarray(u, dtype=float) / (0.5 * np.asarray(diameter, dtype=float) * RPM_TO_RAD_S)


def pitch_diameter(u, speed_rpm):
    r"""Pitch diameter on which the buckets move at speed :math:`u` at a rotational speed.

    .. math:: D = \frac{60\, u}{\pi n}

    Parameters
    ----------
    u : float or array_like
        Bucket speed [m/s].
    speed_rpm : float or array_like
        Rotational speed [rpm].

    Returns
    -------
    diameter : float or numpy.ndarray
        Pitch diameter [m].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.5 solved for the diameter.

    Examples
    --------
    >>> round(float(pitch_diameter(31.4159265, 600.0)), 6)
    1.0
    """
    return 2.0 * np.asarray(u, dtype=float) / (np.asarray(speed_rpm, dtype=float) * RPM_TO_RAD_S)


def speed_ratio(u, head, g=STANDARD_GRAVITY):
    r"""Peripheral velocity factor of a Pelton runner.

    .. math:: \varphi = \frac{u}{\sqrt{2 g H}}

    Parameters
    ----------
    u : float or array_like
        Bucket speed on the pitch circle [m/s].
    head : float or array_like
        Net head [m].
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    phi : float or numpy.ndarray
        Peripheral velocity factor [-].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.6.

    Examples
    --------
    >>> round(float(speed_ratio(49.5, 500.0)), 4)
    0.4999
    """
    return np.asarray(u, dtype=float) / spouting_velocity(head, g)


def jet_speed_ratio(phi, cv):
    r"""The peripheral velocity factor on the jet's own velocity head: :math:`u / V_j = \varphi / C_v`.

    :math:`\varphi` (:func:`speed_ratio`) is one definition, :math:`u / \sqrt{2 g H}`. A design
    takes :math:`H` as the net head at the nozzle, where :math:`V_j = C_v \sqrt{2 g H}`; a
    simulation is given its jet, not its head, and takes :math:`H` as the jet's velocity head
    :math:`V_j^2 / 2g` (:math:`C_v = 1` from there on), so its :math:`\varphi` is :math:`u / V_j`
    (the ``phi`` of the cases and ``motion.phi`` of a case file). This converts the first into
    the second.

    Parameters
    ----------
    phi : float or array_like
        :math:`u / \sqrt{2 g H}` on the net head [-].
    cv : float or array_like
        Nozzle velocity coefficient [-].

    Returns
    -------
    float or numpy.ndarray
        :math:`u / V_j` [-].

    Examples
    --------
    >>> float(jet_speed_ratio(optimum_speed_ratio(0.97), 0.97))
    0.5
    """
    return np.asarray(phi, dtype=float) / np.asarray(cv, dtype=float)


def optimum_speed_ratio(cv=1.0):
    r"""Peripheral velocity factor of maximum hydraulic efficiency, :math:`\varphi_{opt} = C_v / 2`.

    Setting :math:`d\eta/d\varphi = 2(1-\cos\beta)(C_v - 2\varphi) = 0` in eq. 3.1.6 gives
    :math:`\varphi = C_v/2`, i.e. :math:`u = V_j/2` (eq. 3.1.5).

    Parameters
    ----------
    cv : float or array_like, optional
        Nozzle velocity coefficient [-].

    Returns
    -------
    phi_opt : float or numpy.ndarray
        Optimum peripheral velocity factor [-].

    References
    ----------
    .. [1] Furnes (2013), eqs. 3.1.5-3.1.6.

    Examples
    --------
    >>> float(optimum_speed_ratio(0.97))
    0.485
    """
    return np.multiply(cv, 0.5)


def hydraulic_power(flow, head, rho, g=STANDARD_GRAVITY):
    r"""Power of a flow under a head.

    .. math:: P_h = \rho g Q H

    Parameters
    ----------
    flow : float or array_like
        Volume flow [m^3/s].
    head : float or array_like
        Net head [m].
    rho : float or array_like
        Water density [kg/m^3].
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    p_h : float or numpy.ndarray
        Hydraulic power [W].

    References
    ----------
    .. [1] White (2011), ch. 11 (turbine power and efficiency).

    Examples
    --------
    >>> round(float(hydraulic_power(1.2, 500.0, 1000.0)) / 1e6, 4)
    5.884
    """
    return np.asarray(rho, dtype=float) * g * np.asarray(flow, dtype=float) * np.asarray(head, dtype=float)


def jet_reaction_force(flow, v_j, u, beta_deg, rho):
    r"""Tangential force of a jet on buckets moving away from it at speed :math:`u`.

    Momentum balance on a control volume moving with the bucket: the relative velocity
    :math:`V_j - u` is turned through :math:`\beta` without change of magnitude, so

    .. math:: F = \rho Q (V_j - u) (1 - \cos\beta)

    With the *relative* flow into one bucket, :math:`Q_R = \tfrac{\pi}{4} d_j^2 (V_j - u)`
    (:func:`relative_flow_rate`), this is the force on a single bucket, :math:`F_R`, eq. 3.1.14;
    with the whole jet flow :math:`Q_A = \tfrac{\pi}{4} d_j^2 V_j` (a runner whose buckets
    intercept all the water) it is the force on the runner, :math:`F_A`, eq. 3.1.15. At
    :math:`\beta = 180^\circ`, :math:`1 - \cos\beta = 2` as printed in the thesis.

    Parameters
    ----------
    flow : float or array_like
        Flow through the control volume, :math:`Q_R` or :math:`Q_A` [m^3/s].
    v_j : float or array_like
        Jet velocity [m/s].
    u : float or array_like
        Bucket speed [m/s].
    beta_deg : float or array_like
        Bucket exit angle (turning of the relative flow) [deg].
    rho : float or array_like
        Water density [kg/m^3].

    Returns
    -------
    force : float or numpy.ndarray
        Force in the direction of bucket motion [N].

    References
    ----------
    .. [1] Furnes (2013), eqs. 3.1.14-3.1.15; White (2011), ch. 3 (momentum on a moving vane).

    Examples
    --------
    >>> round(float(jet_reaction_force(0.1, 40.0, 20.0, 180.0, 1000.0)), 6)
    4000.0
    """
    return (
        np.asarray(rho, dtype=float)
        * np.asarray(flow, dtype=float)
        * (np.asarray(v_j, dtype=float) - u)
        * (1.0 - np.cos(np.radians(beta_deg)))
    )


def relative_flow_rate(d_j, v_j, u):
    r"""Flow entering one bucket that moves away from the jet at speed :math:`u`.

    .. math:: Q_R = \frac{\pi d_j^2}{4} (V_j - u)

    Parameters
    ----------
    d_j : float or array_like
        Jet diameter [m].
    v_j : float or array_like
        Jet velocity [m/s].
    u : float or array_like
        Bucket speed [m/s].

    Returns
    -------
    q_r : float or numpy.ndarray
        Relative flow [m^3/s].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.12 (printed with :math:`\pi d_j/4`; the area is :math:`\pi d_j^2/4`).

    Examples
    --------
    >>> round(float(relative_flow_rate(0.1, 40.0, 20.0)), 6)
    0.15708
    """
    return 0.25 * np.pi * np.asarray(d_j, dtype=float) ** 2 * (np.asarray(v_j, dtype=float) - u)


def runner_torque(flow, pitch_diameter, v_j, u, beta_deg, rho):
    r"""Torque of the jets on a Pelton runner, the runner force times the pitch radius.

    .. math:: T = \rho Q \frac{D}{2} (V_j - u)(1 - \cos\beta)
              \;\xrightarrow{\beta = 180^\circ}\; \rho Q D (V_j - u)

    Parameters
    ----------
    flow : float or array_like
        Total flow of all jets [m^3/s].
    pitch_diameter : float or array_like
        Pitch-circle diameter :math:`D` [m].
    v_j : float or array_like
        Jet velocity [m/s].
    u : float or array_like
        Bucket speed on the pitch circle [m/s].
    beta_deg : float or array_like
        Bucket exit angle [deg].
    rho : float or array_like
        Water density [kg/m^3].

    Returns
    -------
    torque : float or numpy.ndarray
        Torque on the runner [N m].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.16 (written there for :math:`\beta = 180^\circ`).

    Examples
    --------
    >>> round(float(runner_torque(1.0, 2.0, 100.0, 50.0, 180.0, 1000.0)), 6)
    100000.0
    """
    return jet_reaction_force(flow, v_j, u, beta_deg, rho) * 0.5 * np.asarray(pitch_diameter, dtype=float)


def runner_power(flow, v_j, u, beta_deg, rho):
    r"""Power delivered to a Pelton runner, runner force times bucket speed.

    .. math:: P = \rho Q u (V_j - u)(1 - \cos\beta)

    It vanishes at :math:`u = 0` (stalled runner) and :math:`u = V_j` (runaway) and is largest
    at :math:`u = V_j / 2`.

    Parameters
    ----------
    flow : float or array_like
        Total flow [m^3/s].
    v_j : float or array_like
        Jet velocity [m/s].
    u : float or array_like
        Bucket speed [m/s].
    beta_deg : float or array_like
        Bucket exit angle [deg].
    rho : float or array_like
        Water density [kg/m^3].

    Returns
    -------
    power : float or numpy.ndarray
        Runner power [W].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.4; White (2011), §11.6.

    Examples
    --------
    >>> runner_power(1.0, 100.0, [0.0, 50.0, 100.0], 180.0, 1000.0).round(6)
    array([      0., 5000000.,       0.])
    """
    return jet_reaction_force(flow, v_j, u, beta_deg, rho) * np.asarray(u, dtype=float)


def hydraulic_efficiency(phi, cv, beta_deg):
    r"""Hydraulic efficiency of a Pelton runner against the peripheral velocity factor.

    Dividing eq. 3.1.4 by :math:`\rho g Q H` with :math:`u = \varphi\sqrt{2gH}` and
    :math:`V_j = C_v\sqrt{2gH}`:

    .. math:: \eta_h = 2 (1 - \cos\beta)\, \varphi (C_v - \varphi)

    Its maximum, at :math:`\varphi = C_v/2`, is :math:`(1 - \cos\beta) C_v^2 / 2`.

    Parameters
    ----------
    phi : float or array_like
        Peripheral velocity factor [-].
    cv : float or array_like
        Nozzle velocity coefficient [-].
    beta_deg : float or array_like
        Bucket exit angle [deg].

    Returns
    -------
    eta : float or numpy.ndarray
        Hydraulic efficiency [-] (nozzle and exit losses included, bucket friction not).

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.6.

    Examples
    --------
    >>> round(float(hydraulic_efficiency(0.5, 1.0, 180.0)), 6)
    1.0
    """
    phi = np.asarray(phi, dtype=float)
    return 2.0 * (1.0 - np.cos(np.radians(beta_deg))) * phi * (cv - phi)


def outlet_tangential_velocity(u, v_j, beta_deg):
    r"""Absolute tangential velocity leaving a Pelton bucket, from the outlet velocity triangle.

    The relative velocity :math:`w = V_j - u` enters along the bucket motion and leaves turned
    through :math:`\beta` with unchanged magnitude, so the absolute tangential component is

    .. math:: V_{t2} = u + (V_j - u)\cos\beta

    Parameters
    ----------
    u : float or array_like
        Bucket speed [m/s].
    v_j : float or array_like
        Jet velocity (the inlet tangential velocity) [m/s].
    beta_deg : float or array_like
        Bucket exit angle [deg].

    Returns
    -------
    v_t2 : float or numpy.ndarray
        Outlet tangential velocity in the direction of bucket motion [m/s].

    References
    ----------
    .. [1] White (2011), §11.6 (Pelton velocity triangles).

    Examples
    --------
    >>> round(float(outlet_tangential_velocity(50.0, 100.0, 180.0)), 6)
    0.0
    """
    u = np.asarray(u, dtype=float)
    return u + (np.asarray(v_j, dtype=float) - u) * np.cos(np.radians(beta_deg))


def euler_torque(flow, r_in, v_t_in, r_out, v_t_out, rho):
    r"""Euler turbine equation: torque on a runner from the change of angular momentum.

    .. math:: T = \rho Q (r_1 V_{t1} - r_2 V_{t2})

    Positive for a turbine (the runner receives the angular momentum the water loses). The
    thesis prints the torque on the fluid, :math:`\rho Q (r_2 V_{t2} - r_1 V_{t1})`.

    Parameters
    ----------
    flow : float or array_like
        Volume flow [m^3/s].
    r_in : float or array_like
        Inlet radius [m].
    v_t_in : float or array_like
        Inlet absolute tangential velocity [m/s].
    r_out : float or array_like
        Outlet radius [m].
    v_t_out : float or array_like
        Outlet absolute tangential velocity [m/s].
    rho : float or array_like
        Water density [kg/m^3].

    Returns
    -------
    torque : float or numpy.ndarray
        Torque on the runner [N m].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.1; White (2011), ch. 11 (Euler turbomachine equations).

    Examples
    --------
    >>> round(float(euler_torque(1.0, 1.0, 100.0, 1.0, 0.0, 1000.0)), 6)
    100000.0
    """
    return np.asarray(rho, dtype=float) * np.asarray(flow, dtype=float) * (
        np.asarray(r_in, dtype=float) * v_t_in - np.asarray(r_out, dtype=float) * v_t_out
    )


def euler_head(u_in, v_t_in, u_out, v_t_out, g=STANDARD_GRAVITY):
    r"""Euler head: specific work transferred to a runner, per unit weight of water.

    .. math:: H_E = \frac{u_1 V_{t1} - u_2 V_{t2}}{g}

    Parameters
    ----------
    u_in : float or array_like
        Blade speed at the inlet [m/s].
    v_t_in : float or array_like
        Inlet absolute tangential velocity [m/s].
    u_out : float or array_like
        Blade speed at the outlet [m/s].
    v_t_out : float or array_like
        Outlet absolute tangential velocity [m/s].
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    head : float or numpy.ndarray
        Euler head [m] (turbine sign convention).

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.2; White (2011), ch. 11 (Euler turbomachine equations).

    Examples
    --------
    >>> round(float(euler_head(50.0, 100.0, 50.0, 0.0, g=10.0)), 6)
    500.0
    """
    return (np.asarray(u_in, dtype=float) * v_t_in - np.asarray(u_out, dtype=float) * v_t_out) / g


def runaway_speed(v_j, pitch_diameter):
    r"""Ideal runaway speed: the speed at which the runner torque (eq. 3.1.16) vanishes, :math:`u = V_j`.

    .. math:: n_R = \frac{60 V_j}{\pi D}

    This is an upper bound for the mechanical design: windage, bucket friction and bearing losses
    hold the measured runaway speed of a unit below it.

    Parameters
    ----------
    v_j : float or array_like
        Jet velocity [m/s].
    pitch_diameter : float or array_like
        Pitch-circle diameter [m].

    Returns
    -------
    n_runaway : float or numpy.ndarray
        Runaway speed [rpm].

    References
    ----------
    .. [1] Furnes (2013), eq. 3.1.16 set to zero.

    Examples
    --------
    >>> round(float(runaway_speed(100.0, 2.0)), 3)
    954.93
    """
    return rotational_speed(v_j, pitch_diameter)


def synchronous_speed(frequency, pole_pairs):
    r"""Speed of a synchronous generator with a number of pole pairs on a grid frequency.

    .. math:: n_s = \frac{60 f}{p} = \frac{120 f}{2p}

    Evaluated by ``fluids.speed_synchronous`` with ``poles = 2 p``.

    Parameters
    ----------
    frequency : float or array_like
        Grid frequency [Hz].
    pole_pairs : int or array_like
        Number of pole pairs :math:`p` [-].

    Returns
    -------
    n : float or numpy.ndarray
        Synchronous speed [rpm].

    References
    ----------
    .. [1] ``fluids.speed_synchronous`` (Bell, C. fluids, 2016-), after All About Circuits,
       *Synchronous Motors*.

    Examples
    --------
    >>> float(synchronous_speed(50.0, 4))
    750.0
    """
    return fluids.speed_synchronous(np.asarray(frequency, dtype=float), poles=2 * np.asarray(pole_pairs))


def power_specific_speed(speed_rpm, power_w, head):
    r"""Dimensional power specific speed in the metric convention (rpm, kW, m).

    .. math:: n_s = \frac{n \sqrt{P / 1\,\mathrm{kW}}}{H^{5/4}}

    Parameters
    ----------
    speed_rpm : float or array_like
        Rotational speed [rpm].
    power_w : float or array_like
        Shaft power [W] (converted to kW inside).
    head : float or array_like
        Net head [m].

    Returns
    -------
    n_s : float or numpy.ndarray
        Specific speed [rpm kW^0.5 m^-1.25].

    References
    ----------
    .. [1] Penche, C. (1998). *Layman's guidebook on how to develop a small hydro site*, European
       Small Hydropower Association, ch. 6 (turbine specific speed).

    Examples
    --------
    >>> round(float(power_specific_speed(750.0, 1e6, 100.0)), 4)
    75.0
    """
    return (
        np.asarray(speed_rpm, dtype=float)
        * np.sqrt(np.asarray(power_w, dtype=float) / 1e3)
        / np.asarray(head, dtype=float) ** 1.25
    )


def dimensionless_specific_speed(speed_rpm, power_w, head, rho, g=STANDARD_GRAVITY):
    r"""Dimensionless power specific speed, in radians.

    .. math:: \Omega_{sp} = \frac{\omega \sqrt{P/\rho}}{(g H)^{5/4}}

    Parameters
    ----------
    speed_rpm : float or array_like
        Rotational speed [rpm].
    power_w : float or array_like
        Shaft power [W].
    head : float or array_like
        Net head [m].
    rho : float or array_like
        Water density [kg/m^3].
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    omega_sp : float or numpy.ndarray
        Dimensionless specific speed [rad].

    References
    ----------
    .. [1] Dixon, S. L., Hall, C. A. (2014). *Fluid Mechanics and Thermodynamics of
       Turbomachinery*, 7th ed., Butterworth-Heinemann, ch. 2 (power specific speed).

    Examples
    --------
    >>> round(float(dimensionless_specific_speed(60.0 / (2 * 3.141592653589793), 1e3, 1.0, 1e3, g=1.0)), 6)
    1.0
    """
    omega = np.asarray(speed_rpm, dtype=float) * RPM_TO_RAD_S
    return omega * np.sqrt(np.asarray(power_w, dtype=float) / rho) / (g * np.asarray(head, dtype=float)) ** 1.25


def flow_specific_speed(speed_rpm, flow, head):
    r"""Flow specific speed :math:`n_q` (rpm, m^3/s, m), as used in European turbine practice.

    .. math:: n_q = \frac{n \sqrt{Q}}{H^{3/4}}

    Evaluated by ``fluids.specific_speed``. For a Pelton runner it is quoted per jet.

    Parameters
    ----------
    speed_rpm : float or array_like
        Rotational speed [rpm].
    flow : float or array_like
        Volume flow [m^3/s].
    head : float or array_like
        Net head [m].

    Returns
    -------
    n_q : float or numpy.ndarray
        Flow specific speed [rpm m^0.75 s^-0.5].

    References
    ----------
    .. [1] ``fluids.specific_speed``, after Hydraulic Institute HI 1.3.

    Examples
    --------
    >>> round(float(flow_specific_speed(750.0, 0.6, 500.0)), 4)
    5.4943
    """
    n_q = np.vectorize(fluids.specific_speed, otypes=[float])(flow, head, speed_rpm)
    return float(n_q) if n_q.ndim == 0 else n_q
