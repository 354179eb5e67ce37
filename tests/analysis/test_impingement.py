"""Theory of a jet striking a plate (`analysis.impingement`): the free-streamline wall pressure
of the plane jet and the water hammer of a Tait fluid."""

import math

import numpy as np
import pytest

from analysis.impingement import tait_water_hammer, wall_pressure_profile


def test_free_streamline_profile_of_the_plane_jet():
    # x / d = (2 / pi)(artanh q + arctan q), P / P_s = 1 - q^2, checked at chosen speeds q
    q = np.array([0.0, 0.3, 0.72, 0.99])
    x = (2.0 / math.pi) * (np.arctanh(q) + np.arctan(q))
    assert wall_pressure_profile(x, 2) == pytest.approx(1.0 - q**2, abs=1e-12)
    # on a plate 2d wide (|x| <= d) the plane jet would leave 0.46 p_s at the edge and carry
    # (4 / pi) arctan(q_edge) = 0.81 of the momentum flux: why the 2D plate is 6d wide
    assert wall_pressure_profile(1.0, 2) == pytest.approx(0.461, abs=0.001)
    q_edge = math.sqrt(1.0 - wall_pressure_profile(1.0, 2))
    assert 4.0 / math.pi * math.atan(q_edge) == pytest.approx(0.806, abs=0.001)
    assert wall_pressure_profile(3.0, 2) < 0.002
    # on the axis (the same formula): 0.31 p_s at the 1.2 d of an inlet too close to the plate
    assert wall_pressure_profile(1.2, 2) == pytest.approx(0.309, abs=0.001)


def test_tait_water_hammer_tends_to_joukowsky_and_solves_the_shock():
    for k in (2.0, 5.0, 40.0):
        p = tait_water_hammer(k)
        r = p / (p - 1.0)  # rho/rho0 behind the shock, from p = rho0 U^2 r / (r - 1)
        assert math.isclose(k**2 / 7.0 * (r**7 - 1.0), p, rel_tol=1e-9)
    assert 1.0 < tait_water_hammer(40.0) / 40.0 < 1.06
