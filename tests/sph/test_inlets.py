"""Inlets: profile tables, delivered mass flow, and a free jet that keeps its shape."""

import math

import numpy as np
import pytest

from sph import ArtificialViscosity, Physics, Scene, Solver
from sph.inlets import Inlet, InletError, Profile, volume_flow
from tests.sph.scenes import sheared_jet_profile


def test_profile_table_from_csv(tmp_path):
    f = tmp_path / "jet.csv"
    f.write_text("# r [m], V [m/s]\n0.0, 10.0\n0.01, 8.0\n")
    p = Profile.from_csv(f)
    assert p(0.005) == pytest.approx(9.0)
    bad = tmp_path / "bad.csv"
    bad.write_text("0.0, 1.0, 2.0\n")
    with pytest.raises(InletError, match="two columns"):
        Profile.from_csv(bad)


def _jet(dim, profile, d, dp, t_end, outputs):
    lo = (-0.05, -0.05, -0.05)[:dim]
    hi = (12 * d, 0.05, 0.05)[:dim]
    scene = Scene(dim=dim, dp=dp, domain_lo=lo, domain_hi=hi)
    axis = (1.0, 0.0, 0.0)[:dim]
    scene.add_inlet(Inlet(centre=(0.0, 0.0, 0.0)[:dim], direction=axis, diameter=d, profile=profile), duration=t_end)
    scene.add_outlet((11.5 * d, 0.0, 0.0), (1.0, 0.0, 0.0))
    solver = Solver(scene, Physics(u_max=max(profile.v), gravity=(0, 0, 0), viscosity=ArtificialViscosity(0.02)))
    times, masses = [], []

    def record(s):
        f = s.fields()
        times.append(s.time)
        masses.append(f.mass[f.fluid].sum())

    solver.run(t_end, output_every=t_end / outputs, on_output=record)
    return solver, np.array(times), np.array(masses)


@pytest.mark.parametrize("dim", [2, 3])
def test_inlet_delivers_rho_integral_of_v_da(dim):
    d = 0.037
    profile = sheared_jet_profile(d / 2)
    solver, t, m = _jet(dim, profile, d, d / (10 if dim == 2 else 6), 0.012 if dim == 2 else 0.008, 8)
    # while the front has not reached the outlet, the fluid mass grows at the inlet's mass flow
    growing = t < 10 * d / 20.55
    rate = np.polyfit(t[growing], m[growing], 1)[0]
    expected = 1000.0 * volume_flow(profile, d, dim)
    assert rate == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize("dim", [2, 3])
def test_free_jet_keeps_speed_and_area_ten_diameters_downstream(dim):
    d, speed = 0.02, 10.0
    dp = d / (8 if dim == 2 else 6)
    solver, _, _ = _jet(dim, Profile.uniform(speed), d, dp, 12 * d / speed, 1)
    f = solver.fields()
    x, v, vol = f.position[f.fluid], f.velocity[f.fluid], f.mass[f.fluid] / 1000.0
    slab = np.abs(x[:, 0] - 10 * d) < 2 * dp
    area = vol[slab].sum() / (4 * dp)
    exact = d if dim == 2 else math.pi * d**2 / 4
    assert v[slab, 0].mean() == pytest.approx(speed, rel=0.02)
    assert area == pytest.approx(exact, rel=0.02)
    assert solver.removed > 0, "the outlet removes the jet's head"


@pytest.mark.parametrize("dim, across, sites, scale", [(2, 5, 5, 1.0), (2, 4, 4, 1.0), (3, 5, 16, 1.227), (3, 10, 80, 0.982)])
def test_the_inlet_lattice_covers_the_section_with_the_nearest_number_of_sites(dim, across, sites, scale):
    # 2D: a site on the axis or dp/2 off it, whichever needs the smaller mass scale: a slot 5 dp
    # wide gets 5 sites of unscaled mass (dp/2 off the axis it would get 4 of 1.25 times); 3D:
    # dp/2 off the axis, as a symmetry plane through it needs
    from sph.inlets import inlet_buffer

    dp = 0.02 / across
    inlet = Inlet(centre=(0.0,) * dim, direction=(1.0,) + (0.0,) * (dim - 1), diameter=0.02, profile=Profile.uniform(1.0))
    pos, radii, volume = inlet_buffer(inlet, dim, dp, 1)
    assert len(radii) == sites
    assert volume / dp**dim == pytest.approx(scale, abs=1e-3)
    # with a symmetry plane through the axis no site may lie on it: the offset lattice
    if dim == 3:
        _, half, _ = inlet_buffer(inlet, dim, dp, 1, mirror=(2, 0.0))
        assert len(half) == {5: 8, 10: 40}[across]
