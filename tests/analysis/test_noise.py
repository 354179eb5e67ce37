"""Velocity noise about the neighbours' linear fit (analysis.noise)."""

import numpy as np
import pytest

from analysis.noise import velocity_noise


def lattice(dim, n, spacing=0.1):
    g = np.arange(n) * spacing
    return np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)


def test_linear_field_on_a_disordered_set_has_no_noise():
    # a linear fit reproduces any linear field exactly, whatever the particle order
    rng = np.random.default_rng(3)
    x = lattice(3, 12) + rng.uniform(-0.02, 0.02, (12**3, 3))
    v = 5.0 + x @ np.array([[0.3, -1.0, 2.0], [1.5, 0.2, 0.0], [0.0, 0.7, -0.4]])
    n = velocity_noise(x, v, 0.17, 3)
    assert n.fitted == n.sampled == len(x)
    assert n.rms < 1e-9


@pytest.mark.parametrize("dim, tolerance", [(2, 0.08), (3, 0.03)])
def test_white_noise_is_measured_at_its_rms(dim, tolerance):
    # independent Gaussian noise sigma per component: |dv| has RMS sigma sqrt(dim); the fit itself
    # averages the neighbours' noise, adding about sigma^2 / N_eff (N_eff ~ 12 neighbours' worth in
    # 2D, ~ 60 in 3D at h = 1.7 dp): 4 % and 1 % of the RMS
    rng = np.random.default_rng(7)
    x = lattice(dim, 40 if dim == 2 else 16)
    sigma = 0.05
    v = np.full((len(x), dim), 2.0) + rng.normal(0.0, sigma, (len(x), dim))
    n = velocity_noise(x, v, 0.17, dim)
    assert n.rms == pytest.approx(sigma * np.sqrt(dim), rel=tolerance)


def test_particles_on_a_line_have_no_fit():
    x = np.c_[np.arange(30) * 0.1, np.zeros(30), np.zeros(30)]
    n = velocity_noise(x, np.ones((30, 3)), 0.17, 3)
    assert n.fitted == 0 and np.isnan(n.rms)


def test_large_sets_are_sampled_reproducibly():
    x = lattice(3, 14)
    v = np.random.default_rng(0).normal(size=x.shape)
    a, b = velocity_noise(x, v, 0.17, 3, sample=500), velocity_noise(x, v, 0.17, 3, sample=500)
    assert a.sampled == 500 and a == b
