"""Small scenes shared by the engine tests (NumPy lattices; the geometry package is tested on its own)."""

import numpy as np

from sph import Profile, Scene


def lattice(lo, hi, dp):
    """Cell-centred lattice points filling the box [lo, hi] at spacing dp."""
    axes = [np.arange(l + dp / 2, h - dp / 4, dp) for l, h in zip(lo, hi)]
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def tank_walls(lo, hi, dp, layers=3):
    """Wall particles around the open-topped box [lo, hi]: ``layers`` layers outside its floor and
    sides, with normals pointing into the box."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    dim = len(lo)
    outer_lo = lo - layers * dp
    outer_hi = hi.copy()
    outer_hi[:-1] += layers * dp
    pts = lattice(outer_lo, outer_hi, dp)
    inside = np.all((pts > lo) & (pts < hi), axis=1)
    pts = pts[~inside]
    # normal: towards the box from the nearest face
    below = np.clip(lo - pts, 0, None)
    above = np.clip(pts - hi, 0, None)
    above[:, -1] = 0.0
    n = below - above
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert pts.shape[1] == dim
    return pts, n


def hydrostatic_scene(dim, dp, depth=0.4, width=0.4, c0=None):
    """A tank of width ``width`` holding water of depth ``depth`` at hydrostatic density."""
    g = 9.81
    c0 = c0 or 10.0 * np.sqrt(2 * g * depth)
    lo = np.zeros(dim)
    hi = np.full(dim, width)
    hi[-1] = depth
    fluid = lattice(lo, hi, dp)
    wall_hi = hi.copy()
    wall_hi[-1] = depth * 1.5
    walls, normals = tank_walls(lo, wall_hi, dp)
    b = c0**2 * 1000.0 / 7.0
    rho = 1000.0 * (1 + 1000.0 * g * (depth - fluid[:, -1]) / b) ** (1 / 7)
    box_lo = lo - 5 * dp
    box_hi = wall_hi + 5 * dp
    scene = Scene(dim=dim, dp=dp, domain_lo=box_lo, domain_hi=box_hi)
    scene.add_fluid(fluid, densities=rho)
    scene.add_body("tank", walls, normals)
    return scene, c0


def sheared_jet_profile(radius):
    """A jet profile with a slow centre and an edge layer, as a nozzle's jet has [m/s], r [m]."""
    return Profile((0.0, 0.22 * radius, 0.97 * radius, radius), (19.3, 20.55, 20.55, 0.0))
