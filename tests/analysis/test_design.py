"""Preliminary Pelton design: textbook worked examples, hand-checked design, constraints and errors."""

import math
import re

import numpy as np
import pytest

from analysis import design, turbine, water


def test_gorla_khan_example_3_2_runner_and_jet_sizing():
    # R. S. R. Gorla, A. A. Khan, "Turbomachinery: Design and Theory", Marcel Dekker 2003, ch. 3,
    # Example 3.2: Pelton wheel, H = 92 m, Q = 0.035 m3/s, overall efficiency 0.82, Cv = 0.95,
    # N = 725 rpm, bucket speed U = 0.45 C1, g = 9.81 m/s2, rho = 1000 kg/m3.
    # By hand:
    #   C1 = 0.95 sqrt(2*9.81*92) = 0.95 * 42.486 = 40.361 m/s
    #   U = 0.45 * 40.361 = 18.163 m/s
    #   D = 60 U / (pi N) = 1089.8 / 2277.7 = 0.47846 m
    #   d = sqrt(4 Q / (pi C1)) = sqrt(0.14 / 126.80) = 0.033228 m,  D/d = 14.399
    #   P = 0.82 * 1000 * 9.81 * 0.035 * 92 = 25.902 kW
    #   Omega_sp = 75.922 rad/s * sqrt(25.902) / (9.81*92)^1.25 = 386.40 / 4946.8 = 0.078111 rad
    # The hand values carry 5 significant digits: tolerance 5e-5 relative (1e-4 for the ratio).
    g = 9.81
    c1 = turbine.jet_velocity(92.0, 0.95, g=g)
    u = 0.45 * c1
    d = turbine.pitch_diameter(u, 725.0)
    d_j = turbine.jet_diameter(0.035, c1)
    p = 0.82 * turbine.hydraulic_power(0.035, 92.0, 1000.0, g=g)
    assert c1 == pytest.approx(40.361, rel=5e-5)
    assert u == pytest.approx(18.163, rel=5e-5)
    assert d == pytest.approx(0.47846, rel=5e-5)
    assert d_j == pytest.approx(0.033228, rel=5e-5)
    assert d / d_j == pytest.approx(14.399, rel=1e-4)
    assert p == pytest.approx(25.902e3, rel=5e-5)
    assert turbine.dimensionless_specific_speed(725.0, p, 92.0, 1000.0, g=g) == pytest.approx(0.078111, rel=5e-5)


def test_gorla_khan_example_3_4_large_high_head_wheel():
    # Same book, Example 3.4: H = 505 m, P = 12900 kW, N = 425 rpm, overall efficiency 0.84,
    # Cv = 0.98, U = 0.46 C, g = 9.81.
    # By hand: Q = 12.9e6 / (0.84*1000*9.81*505) = 3.0999 m3/s; C = 0.98 * 99.539 = 97.549 m/s;
    #   U = 44.872 m/s; D = 60*44.872/(pi*425) = 2.0165 m; d = sqrt(4*3.0999/(pi*97.549)) = 0.20115 m.
    g = 9.81
    q = 12.9e6 / (0.84 * turbine.hydraulic_power(1.0, 505.0, 1000.0, g=g))
    c = turbine.jet_velocity(505.0, 0.98, g=g)
    assert q == pytest.approx(3.0999, rel=5e-5)
    assert c == pytest.approx(97.549, rel=5e-5)
    assert turbine.pitch_diameter(0.46 * c, 425.0) == pytest.approx(2.0165, rel=5e-5)
    assert turbine.jet_diameter(q, c) == pytest.approx(0.20115, rel=5e-5)


def test_design_of_the_built_in_example_checked_by_hand():
    # H = 500 m, Q = 1.2 m3/s, 2 jets, 50 Hz, Cv = 0.97, beta = 165 deg, 20 degC, g = 9.80665.
    # sqrt(2gH) = 99.0285 m/s; Vj = 96.0577 m/s; d_j = sqrt(4*0.6/(pi*96.0577)) = 0.089179 m;
    # phi = 0.485, u = 48.0288 m/s; eta = 2*1.965926*0.485^2 = 0.92487;
    # rho g Q H = 998.207*9.80665*1.2*500 = 5.8734 MW, P = 5.4322 MW, P per jet = 2716.1 kW;
    # n_s,jet = 85.49/500^0.243 = 18.883 -> n_target = 18.883*2364.4/52.116 = 856.7 rpm;
    # D_ref = 60*48.0288/(pi*856.7) = 1.0707 m; at 1000 rpm phi = 0.566, at 750 rpm phi = 0.425:
    # 750 rpm (4 pole pairs) is closer to 0.485. D = 60*48.0288/(pi*750) = 1.22304 m,
    # D/d_j = 13.714; buckets ceil(15 + 6.857) = 22; B = 3.1*0.089179 = 0.27646 m;
    # T = P/omega = 5.4322e6/78.540 = 69.164 kN m; runaway = 60*96.0577/(pi*1.22304) = 1500 rpm;
    # n_s = 750*sqrt(5432.2)/2364.4 = 23.380.
    d = design.preliminary_design(500.0, 1.2, jets=2, frequency=50.0)
    assert (d.pole_pairs, d.speed_rpm, d.n_buckets) == (4, 750.0, 22)
    hand = {
        "jet_velocity_m_s": 96.0577,
        "jet_diameter_m": 0.089179,
        "efficiency_hydraulic": 0.92487,
        "speed_target_rpm": 856.7,
        "pitch_diameter_m": 1.22304,
        "jet_ratio": 13.714,
        "bucket_width_m": 0.27646,
        "power_w": 5.4322e6,
        "torque_nm": 69.164e3,
        "runaway_speed_rpm": 1500.0,
        "specific_speed": 23.380,
    }
    for key, value in hand.items():
        # Hand arithmetic kept 4-6 significant digits: 1e-4 relative.
        assert getattr(d, key) == pytest.approx(value, rel=1e-4), key
    assert d.warnings == ()


@pytest.mark.parametrize(
    "head, flow, jets, frequency", [(500.0, 1.2, 2, 50.0), (1200.0, 3.0, 5, 60.0), (150.0, 0.3, 1, 50.0)]
)
def test_design_conserves_energy_and_chooses_the_closest_phi(head, flow, jets, frequency):
    d = design.preliminary_design(head, flow, jets=jets, frequency=frequency)
    omega = d.speed_rpm * 2.0 * math.pi / 60.0
    # Power = torque x angular speed = efficiency x rho g Q H (energy balance on the runner).
    assert d.torque_nm * omega == pytest.approx(d.power_w, rel=1e-12)
    assert d.power_w == pytest.approx(d.efficiency_hydraulic * d.hydraulic_power_w, rel=1e-12)
    assert d.phi == pytest.approx(d.cv / 2.0, rel=1e-12)
    assert turbine.peripheral_speed(d.pitch_diameter_m, d.speed_rpm) == pytest.approx(d.bucket_speed_m_s, rel=1e-12)
    # At phi = Cv/2 the runaway speed (u = Vj) is exactly twice the design speed.
    assert d.runaway_speed_rpm == pytest.approx(2.0 * d.speed_rpm, rel=1e-12)
    # The synchronous speed is 60 f / p, and no other pole count puts the reference runner
    # (sized for phi_opt at the experience speed) closer to phi_opt.
    assert d.speed_rpm == pytest.approx(60.0 * frequency / d.pole_pairs, rel=1e-12)
    p = np.arange(1, 200)
    miss = np.abs(d.phi * (60.0 * frequency / p) / d.speed_target_rpm - d.phi)
    assert d.pole_pairs == p[np.argmin(miss)]
    # The experience speed reproduces the de Siervo & Lugaresi per-jet specific speed.
    p_jet_kw = d.power_w / jets / 1e3
    assert d.speed_target_rpm * math.sqrt(p_jet_kw) / head**1.25 == pytest.approx(85.49 * head**-0.243, rel=1e-12)
    assert d.n_buckets == math.ceil(15.0 + d.pitch_diameter_m / (2.0 * d.jet_diameter_m))
    assert d.density_kg_m3 == pytest.approx(water.density(293.15), rel=1e-12)


def test_bucket_count_follows_tygun():
    # z = 15 + D/(2 d): D/d = 12 gives exactly 21, D/d = 12.2 gives 21.1, rounded up to 22.
    assert design.number_of_buckets(1.2, 0.1) == 21
    assert design.number_of_buckets(1.22, 0.1) == 22


def test_low_head_design_is_warned_about_jet_ratio():
    d = design.preliminary_design(50.0, 1.0, jets=1)
    assert d.jet_ratio < design.JET_RATIO_LIMITS[0]
    assert len(d.warnings) == 2 and "D/d_j" in d.warnings[0] and "no Pelton site" in d.warnings[1]


@pytest.mark.parametrize("head, flow, jets, expected", [
    (500.0, 1.2, 2, []),  # the example: a Pelton site
    (1800.0, 0.5, 1, []),
    (50.0, 10.0, 1, ["D/d_j", "n_q = 10.97 lies above the Pelton range", "jet diameter 0.65 m"]),  # issue 24: 4.45 m at 65 rpm
    (1000.0, 1e4, 6, ["jet diameter 3.95 m is past built Pelton jets"]),  # issue 25: d_j = 3.95 m, D = 56 m
    (2500.0, 1.0, 1, ["above the highest built Pelton head"]),
])
def test_sites_outside_the_pelton_range_are_warned(head, flow, jets, expected):
    d = design.preliminary_design(head, flow, jets=jets)
    assert len(d.warnings) == len(expected) and all(e in w for e, w in zip(expected, d.warnings)), d.warnings


@pytest.mark.parametrize("head, flow, message", [
    (1e308, 1e308, "head must lie between 1 and 10000 m"),
    (500.0, 1e300, "flow must lie between 1e-05 and 100000 m^3/s"),
    (0.5, 1.0, "head must lie between"),
    (500.0, 1e-7, "flow must lie between"),
])
def test_heads_and_flows_past_any_site_are_refused(head, flow, message):
    with pytest.raises(design.DesignInputError, match=re.escape(message)):
        design.preliminary_design(head, flow)


def test_jets_too_small_for_any_synchronous_speed_are_infeasible():
    # 6 jets of 1.7 l/s at 500 m: d_j = 4.7 mm, while 3000 rpm already needs D = 0.306 m.
    with pytest.raises(design.InfeasibleDesignError, match=r"D/d_j <= 30 .* 1 pole pair \(3000 rpm\)"):
        design.preliminary_design(500.0, 0.01, jets=6)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"head": 0.0}, "head must be a positive"),
        ({"head": -10.0}, "head must be a positive"),
        ({"flow": 0.0}, "flow must be a positive"),
        ({"flow": float("inf")}, "flow must be a positive"),
        ({"jets": 0}, "jets must be an integer from 1 to 6"),
        ({"jets": 7}, "jets must be an integer from 1 to 6"),
        ({"jets": 2.5}, "jets must be an integer from 1 to 6"),
        ({"frequency": 55.0}, "frequency must be 50 or 60"),
        ({"cv": 1.05}, "cv must not exceed 1"),
        ({"cv": 0.0}, "cv must be a positive"),
        ({"beta_deg": 190.0}, "beta must not exceed 180"),
    ],
)
def test_bad_inputs_name_the_problem(kwargs, message):
    args = {"head": 500.0, "flow": 1.2, **kwargs}
    with pytest.raises(design.DesignInputError, match=message):
        design.preliminary_design(**args)


def test_temperature_outside_liquid_range_is_refused():
    with pytest.raises(water.WaterStateError):
        design.preliminary_design(500.0, 1.2, temperature_c=105.0)


def test_performance_curve_from_stall_to_runaway():
    d = design.preliminary_design(500.0, 1.2, jets=2)
    c = design.performance_curve(d, n_points=201)
    i_design = np.argmax(c["efficiency_hydraulic"])
    assert c["phi"][i_design] == pytest.approx(d.phi, rel=1e-12)
    assert c["efficiency_hydraulic"][i_design] == pytest.approx(d.efficiency_hydraulic, rel=1e-12)
    assert c["speed_rpm"][i_design] == pytest.approx(d.speed_rpm, rel=1e-12)
    # Torque is linear in u: at stall it is twice the design torque (Vj - 0 = 2 (Vj - Vj/2)), zero at runaway.
    assert c["torque_nm"][0] == pytest.approx(2.0 * d.torque_nm, rel=1e-12)
    assert c["torque_nm"][-1] == pytest.approx(0.0, abs=1e-6 * d.torque_nm)
    assert c["power_w"][[0, -1]] == pytest.approx([0.0, 0.0], abs=1e-6 * d.power_w)
