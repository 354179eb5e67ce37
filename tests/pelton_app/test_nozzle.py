"""Klemetsen's measured jet: the thesis's fit, continuous, sampled into an sph.Profile."""

import pytest

from pelton_app.nozzle import JET_RADIUS, klemetsen_profile, klemetsen_speed


def test_klemetsen_profile_matches_the_seed_formulas_and_is_continuous():
    mm = 2.0
    wake = 19.3 + 0.0286 * mm + 0.042 * mm**2 + 0.0369 * mm**3 - 0.0075 * mm**4
    assert klemetsen_speed(0.002) == pytest.approx(wake)
    assert klemetsen_speed(0.0182) == pytest.approx(20.55 / 0.0005 * (0.0185 - 0.0182))
    # the three pieces meet at 4.12 mm and at 18 mm (the seed's polynomial reaches 20.55 there)
    for r in (0.00412, 0.018):
        assert klemetsen_speed(r - 1e-9) == pytest.approx(klemetsen_speed(r + 1e-9), abs=2e-3)
    p = klemetsen_profile()
    assert p(0.01) == pytest.approx(20.55) and p(0.0185) == pytest.approx(0.0, abs=1e-9)


def test_the_profile_rescales_the_shape_to_another_jet():
    p = klemetsen_profile(radius=0.05)
    assert max(p.r) == pytest.approx(0.05) and max(p.v) == pytest.approx(20.55)
    assert p(0.01 * 0.05 / JET_RADIUS) == pytest.approx(klemetsen_profile()(0.01))
