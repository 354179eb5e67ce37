"""Rigid boundary bodies: prescribed kinematics and the load the fluid exerts on them.

Kinematics of body b (rotation about the axis a through c0 + D(t), translation D(t)):

    x(t) = c0 + D(t) + R(theta(t), a) (x_ref - c0)
    v    = V(t) + omega(t) a x r,              r = x - c0 - D(t)
    acc  = dV/dt + (d omega/dt) a x r + omega^2 a x (a x r)

with theta(t) and D(t) the exact integrals of the piecewise-linear omega and V tables
(Rodrigues' rotation formula for R). Times and angles are float64.

The load: F_b = sum_{w in b} m_w a_w and T_b = sum_{w in b} (x_w - p_b) x m_w a_w about the
body's axis point p_b, accumulated with float64 atomics.
"""

from __future__ import annotations

import numpy as np
import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.func
def table_segment(times: wp.array(dtype=wp.float64), start: int, count: int, t: wp.float64):
    """Index k in [start, start + count - 1] of the table segment containing t (last one past the end)."""
    k = start
    for m in range(start + 1, start + count):
        if times[m] <= t:
            k = m
    return k


@wp.func
def table_value_and_slope(times: wp.array(dtype=wp.float64), values: wp.array(dtype=wp.float64), start: int, count: int, t: wp.float64):
    """Piecewise-linear value and slope at time t."""
    k = table_segment(times, start, count, t)
    v = values[k]
    slope = wp.float64(0.0)
    if k + 1 < start + count:
        slope = (values[k + 1] - v) / (times[k + 1] - times[k])
        return v + slope * (t - times[k]), slope
    return v, slope


@wp.func
def table_integral(times: wp.array(dtype=wp.float64), values: wp.array(dtype=wp.float64), cumulative: wp.array(dtype=wp.float64), start: int, count: int, t: wp.float64):
    """Exact integral from 0 to t of the piecewise-linear table (``cumulative`` holds it at the table times)."""
    k = table_segment(times, start, count, t)
    dt = t - times[k]
    v = values[k]
    slope = wp.float64(0.0)
    if k + 1 < start + count:
        slope = (values[k + 1] - v) / (times[k + 1] - times[k])
    return cumulative[k] + v * dt + wp.float64(0.5) * slope * dt * dt


@wp.func
def rotate(v: wp.vec3d, axis: wp.vec3d, angle: wp.float64):
    """Rodrigues' rotation of v about the unit axis by angle [rad]."""
    c = wp.cos(angle)
    s = wp.sin(angle)
    return v * c + wp.cross(axis, v) * s + axis * (wp.dot(axis, v) * (wp.float64(1.0) - c))


@wp.func
def rotate_symmetric(diagonal: wp.vec3, off_diagonal: wp.vec3, axis: wp.vec3d, angle: wp.float64):
    """R G R^T of the symmetric G given by its diagonal (xx, yy, zz) and off-diagonal (xy, xz, yz)
    parts, R the rotation about the unit axis by angle [rad]; returned as the same two parts."""
    g = wp.mat33d(wp.float64(diagonal[0]), wp.float64(off_diagonal[0]), wp.float64(off_diagonal[1]),
                  wp.float64(off_diagonal[0]), wp.float64(diagonal[1]), wp.float64(off_diagonal[2]),
                  wp.float64(off_diagonal[1]), wp.float64(off_diagonal[2]), wp.float64(diagonal[2]))
    r = wp.quat_to_matrix(wp.quat_from_axis_angle(axis, angle))  # the rotation of :func:`rotate`
    t = r * g * wp.transpose(r)
    return wp.vec3(wp.vec3d(t[0, 0], t[1, 1], t[2, 2])), wp.vec3(wp.vec3d(t[0, 1], t[0, 2], t[1, 2]))


class MotionTables:
    """Device copies of every body's motion tables, flattened: channel 0 is omega, 1-3 are V."""

    def __init__(self, bodies, device):
        times, values, cumulative, start, count, centre, axis = [], [], [], [], [], [], []
        offset = 0
        for body in bodies:
            m = body.motion
            if m is None:
                t = np.zeros(1)
                channels = np.zeros((4, 1))
                c, a = np.zeros(3), np.array([0.0, 0.0, 1.0])
            else:
                t = np.asarray(m.times, float)
                channels = np.vstack([np.asarray(m.omega, float)[None, :], np.asarray(m.velocity, float).T])
                c, a = np.asarray(m.centre, float), np.asarray(m.axis, float) / np.linalg.norm(m.axis)
            for ch in channels:
                times.append(t)
                values.append(ch)
                cumulative.append(np.concatenate([[0.0], np.cumsum(0.5 * (ch[1:] + ch[:-1]) * np.diff(t))]))
            start.append(offset)
            count.append(len(t))
            offset += 4 * len(t)
            centre.append(c)
            axis.append(a)
        f64 = wp.float64
        self.times = wp.array(np.concatenate(times), dtype=f64, device=device)
        self.values = wp.array(np.concatenate(values), dtype=f64, device=device)
        self.cumulative = wp.array(np.concatenate(cumulative), dtype=f64, device=device)
        self.start = wp.array(np.asarray(start, np.int32), dtype=int, device=device)
        self.count = wp.array(np.asarray(count, np.int32), dtype=int, device=device)
        self.centre = wp.array(np.asarray(centre), dtype=wp.vec3d, device=device)
        self.axis = wp.array(np.asarray(axis), dtype=wp.vec3d, device=device)


@wp.kernel
def body_kinematics(
    t_now: wp.array(dtype=wp.float64),
    dt: wp.array(dtype=wp.float64),
    dt_fraction: wp.float64,
    kind: wp.array(dtype=int),
    ref_pos: wp.array(dtype=wp.vec3d),
    body_moving: wp.array(dtype=int),
    times: wp.array(dtype=wp.float64),
    values: wp.array(dtype=wp.float64),
    cumulative: wp.array(dtype=wp.float64),
    start: wp.array(dtype=int),
    count: wp.array(dtype=int),
    centre: wp.array(dtype=wp.vec3d),
    axis: wp.array(dtype=wp.vec3d),
    pos: wp.array(dtype=wp.vec3d),
    vel: wp.array(dtype=wp.vec3),
    wall_acc: wp.array(dtype=wp.vec3),
    turn_normals: int,
    ref_normal: wp.array(dtype=wp.vec3),
    normal: wp.array(dtype=wp.vec3),
    turn_curvature: int,
    ref_g_diagonal: wp.array(dtype=wp.vec3),
    ref_g_off_diagonal: wp.array(dtype=wp.vec3),
    g_diagonal: wp.array(dtype=wp.vec3),
    g_off_diagonal: wp.array(dtype=wp.vec3),
    spin: wp.array(dtype=wp.vec3),
):
    """Position, velocity and acceleration of moving boundary particles at t_now + dt_fraction dt
    (with ``turn_normals``, their normals turned with them from ``ref_normal``; with
    ``turn_curvature``, their curvature tensors G = R G_ref R^T and each body's angular velocity
    ``spin`` [rad/s], indexed by body, for the wall pressure's centripetal and Coriolis terms;
    every particle of a body writes the same value)."""
    i = wp.tid()
    b = kind[i]
    if b < 0:
        return
    if body_moving[b] == 0:
        return
    t = t_now[0] + dt_fraction * dt[0]
    n = count[b]
    s0 = start[b]
    omega, alpha = table_value_and_slope(times, values, s0, n, t)
    theta = table_integral(times, values, cumulative, s0, n, t)
    vx, ax = table_value_and_slope(times, values, s0 + n, n, t)
    vy, ay = table_value_and_slope(times, values, s0 + 2 * n, n, t)
    vz, az = table_value_and_slope(times, values, s0 + 3 * n, n, t)
    dx = table_integral(times, values, cumulative, s0 + n, n, t)
    dy = table_integral(times, values, cumulative, s0 + 2 * n, n, t)
    dz = table_integral(times, values, cumulative, s0 + 3 * n, n, t)
    a = axis[b]
    c = centre[b] + wp.vec3d(dx, dy, dz)
    r = rotate(ref_pos[i] - centre[b], a, theta)
    pos[i] = c + r
    omega_r = wp.cross(a, r)
    vel[i] = wp.vec3(wp.vec3d(vx, vy, vz) + omega * omega_r)
    wall_acc[i] = wp.vec3(wp.vec3d(ax, ay, az) + alpha * omega_r + omega * omega * wp.cross(a, omega_r))
    if turn_normals != 0:
        normal[i] = wp.vec3(rotate(wp.vec3d(ref_normal[i]), a, theta))
    if turn_curvature != 0:
        turned_diagonal, turned_off_diagonal = rotate_symmetric(ref_g_diagonal[i], ref_g_off_diagonal[i], a, theta)
        g_diagonal[i] = turned_diagonal
        g_off_diagonal[i] = turned_off_diagonal
        spin[b] = wp.vec3(a * omega)


@wp.kernel
def accumulate_body_loads(
    pos: wp.array(dtype=wp.vec3d),
    acc: wp.array(dtype=wp.vec3),
    mass: wp.array(dtype=float),
    kind: wp.array(dtype=int),
    body_tracked: wp.array(dtype=int),
    axis_point: wp.array(dtype=wp.vec3d),
    force: wp.array(dtype=wp.vec3d),
    torque: wp.array(dtype=wp.vec3d),
):
    """F_b += m_w a_w, T_b += (x_w - p_b) x m_w a_w over the wetted particles of tracked bodies."""
    i = wp.tid()
    b = kind[i]
    if b < 0:
        return
    if body_tracked[b] == 0:
        return
    a = acc[i]
    if a[0] == 0.0 and a[1] == 0.0 and a[2] == 0.0:
        return
    f = wp.vec3d(a) * wp.float64(mass[i])
    wp.atomic_add(force, b, f)
    wp.atomic_add(torque, b, wp.cross(pos[i] - axis_point[b], f))


@wp.kernel
def record_body_loads(
    force: wp.array(dtype=wp.vec3d),
    torque: wp.array(dtype=wp.vec3d),
    n_recorded: wp.array(dtype=int),
    capacity: int,
    series_force: wp.array2d(dtype=wp.vec3d),
    series_torque: wp.array2d(dtype=wp.vec3d),
):
    """Append this step's loads (evaluated at t + dt/2) to the time-series buffer."""
    b = wp.tid()
    k = n_recorded[0]
    if k < capacity:
        series_force[k, b] = force[b]
        series_torque[k, b] = torque[b]
