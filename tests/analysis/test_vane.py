"""Theory of the turned jet: momentum balance, outflow statistics, boundary-layer loss."""

import numpy as np
import pytest

from analysis.vane import boundary_layer_speed_ratio, momentum_force, skin_friction, turned_jet


@pytest.mark.parametrize("beta", [90.0, 165.0])
def test_the_force_along_the_jet_is_rho_q_v_one_minus_cos_beta(beta):
    f = momentum_force(1000.0, 2e-3, 20.0, beta)
    assert f[0] == pytest.approx(1000.0 * 2e-3 * 20.0 * (1.0 - np.cos(np.radians(beta))))
    assert f[1] == pytest.approx(-1000.0 * 2e-3 * 20.0 * np.sin(np.radians(beta)))


def test_a_slower_outflow_pushes_less_when_turned_back():
    assert momentum_force(1000.0, 1e-3, 20.0, 165.0, exit_speed=18.0)[0] < momentum_force(1000.0, 1e-3, 20.0, 165.0)[0]


def test_turned_jet_reads_angle_speed_and_energy_of_the_main_flow_only():
    rng = np.random.default_rng(1)
    beta = np.radians(rng.uniform(149.0, 151.0, 200))
    speed = rng.uniform(18.8, 19.2, 200)
    v = np.stack([speed * np.cos(beta), speed * np.sin(beta)], axis=1)
    strays = np.array([[0.0, 1.0], [5.0, 5.0]])  # slow spray, a drop flung aside
    t = turned_jet(np.vstack([v, strays]), 20.0, [1.0, 0.0])
    assert t.used == 200
    assert t.angle_deg == pytest.approx(150.0, abs=0.3)
    assert t.speed_ratio == pytest.approx(0.95, abs=0.005)
    assert t.energy_ratio == pytest.approx(np.mean(speed**2) / 400.0, rel=1e-9)


def test_skin_friction_is_blasius_then_schlichting():
    assert skin_friction(1e4) == pytest.approx(1.328e-2)
    assert skin_friction(1e6) == pytest.approx(0.074 / 1e6**0.2)
    with pytest.raises(ValueError):
        skin_friction(0.0)


def test_the_boundary_layer_loss_shrinks_with_a_thicker_sheet_and_vanishes_without_wall():
    thin = boundary_layer_speed_ratio(20.0, 0.1, 0.002, 1e-6)
    thick = boundary_layer_speed_ratio(20.0, 0.1, 0.02, 1e-6)
    assert thin < thick < 1.0
    assert boundary_layer_speed_ratio(20.0, 1e-9, 0.01, 1e-6) == pytest.approx(1.0, abs=1e-6)
