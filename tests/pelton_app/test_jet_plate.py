"""The ``jet-plate`` verification case: the 2D slot jet at d/dp = 10 (about 10 s on two CPU
cores), its reference profiles, and its inputs."""

import json

import numpy as np
import pytest

from pelton_app import cases
from pelton_app.cases import jet_plate, tank
from pelton_app.cases.result import CONTRACT_KEYS, VerifyInputError


@pytest.fixture(scope="module")
def coarse_2d():
    """The 2D case at d/dp = 10 over the full run (tU/L = 40), as a dict."""
    return jet_plate.run(dp=jet_plate.DIAMETER / 10, dim=2).to_dict()


def test_registered_and_json_ready(coarse_2d):
    assert cases.get_case("jet-plate") is jet_plate
    assert list(coarse_2d)[: len(CONTRACT_KEYS)] == list(CONTRACT_KEYS)
    assert json.loads(json.dumps(coarse_2d)) == coarse_2d
    assert (coarse_2d["dim"], coarse_2d["walls"], coarse_2d["d_over_dp"]) == (2, "adami", 10)


def test_stagnation_pressure_of_the_2d_slot_jet_within_tolerance(coarse_2d):
    # measured at d/dp = 10 on the CPU (2026-12-12): error 0.118, scatter 0.119, mean 0.914,
    # wall mean 0.925 (d/dp = 20 halves error and scatter); the tolerances leave about 2/3 as
    # much again for other machines and Warp versions, and fail on the 1.3-1.4 p_s of an
    # inlet placed too close to the plate (1.2 d, the first experiment of issue 5)
    assert coarse_2d["error"] < 0.2
    assert coarse_2d["scatter"] < 0.2
    assert 0.8 < coarse_2d["mean_ratio"] < 1.1
    assert 0.8 < coarse_2d["wall_mean_ratio"] < 1.1
    # the window lies well after the impact, whose water hammer (2 c0 / U0 = 20 p_s at first
    # contact) dominates the thesis's own window
    assert coarse_2d["thesis_window_error"] > coarse_2d["error"]


def test_force_and_penetration_of_the_2d_slot_jet(coarse_2d):
    # the 6d plate carries the whole momentum flux rho Q U0 (the exact profile gives 0.9995)
    assert coarse_2d["force_ratio"] == pytest.approx(1.0, abs=0.08)
    assert coarse_2d["penetrating"] == 0
    # over the whole run no fluid goes below the plate surface, so nothing is said about it
    assert coarse_2d["penetrating_max"] == 0 and coarse_2d["penetration_depth_dp"] == 0.0
    assert not any("below the plate surface" in w for w in coarse_2d["warnings"])


def test_time_series_and_profile(coarse_2d):
    s = coarse_2d["stagnation"]
    t = np.array(s["tU_L"])
    assert len(t) == len(s["p_rhoU2"]) == len(s["p_wall_rhoU2"])
    assert t[0] == pytest.approx(jet_plate.OUTPUT_DT) and t[-1] == pytest.approx(jet_plate.T_END)
    # no water at the probe before the front arrives at tU/L = 1: it reads empty, not zero
    assert s["p_rhoU2"][0] is None
    # the water hammer of the impact: about (2 c0 / U0) p_s = 10 rho U0^2 at first contact
    assert 4.0 < max(v for v in s["p_wall_rhoU2"] if v is not None) < 15.0
    p = coarse_2d["profile"]
    measured, reference = np.array(p["Pw_Ps"], float), np.array(p["Pw_Ps_reference"])
    assert len(measured) == len(p["r_d"]) == jet_plate.PROFILE_BINS
    # the wall pressure falls off like the free-streamline solution: at d/dp = 10 it lies
    # 0.03-0.08 p_s below it (0.01-0.07 at d/dp = 20), the tolerance is 0.12 p_s
    assert np.max(np.abs(measured - reference)) < 0.12
    assert np.all(np.diff(measured) < 0.0)


def test_scene_of_the_thesis_3d_setup():
    scene, inlet, plate = jet_plate.jet_scene(3, jet_plate.DIAMETER / 10, 1e-3, jet_plate.SPEED, tank.physics_default("h_over_dp"))
    z = scene.fluid_positions[:, 2]
    # the front at the gap L, the column 2d long up to the inlet plane (thesis: z = 0.05-0.45 m
    # over a plate top at 0.01 m)
    assert z.min() == pytest.approx(jet_plate.GAP + 0.01)
    assert z.max() == pytest.approx(jet_plate.GAP + 2 * jet_plate.DIAMETER - 0.01)
    assert inlet.centre[2] == pytest.approx(jet_plate.GAP + 2 * jet_plate.DIAMETER)
    assert np.ptp(plate[:, 0]) == pytest.approx(0.4 - jet_plate.DIAMETER / 10)
    assert plate[:, 2].max() < 0.0
    assert np.all(np.linalg.norm(scene.fluid_velocities - [0, 0, -jet_plate.SPEED], axis=1) == 0.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [({"dp": 0.03}, "does not divide"), ({"dp": 0.1}, "too coarse"), ({"dim": 4}, "dim"), ({"walls": "slip"}, "wall"), ({"t_end": 10.0}, "before the window")],
)
def test_bad_inputs_are_refused(kwargs, message):
    with pytest.raises(VerifyInputError, match=message):
        jet_plate.run(**kwargs)
