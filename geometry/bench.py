"""Timing of the particle samplers at about a million particles: ``python3 -m geometry.bench``.

Each case picks the spacing dp that gives the target number of particles from the measure of its
shape (volume, or area times the band depth), samples it once and reports the wall-clock time.
Pass ``--particles 1e5`` for a quick run and ``--json`` for one JSON object per case.
"""

import argparse
import json
import math
import time

import trimesh

from geometry.bucket import double_cup, klemetsen
from geometry.particles import (boundary_particles_box, boundary_particles_mesh,
                                boundary_particles_polyline, fill_box, fill_cylinder, fill_mesh)

#: Wall layers of the boundary cases: they cover the Wendland support 2h for h = 1.5 dp.
LAYERS = 3


def cases(target):
    """The benchmark cases: (name, dp [m], function of dp returning particle arrays).

    Parameters
    ----------
    target : float
        Wanted number of particles per case.

    Returns
    -------
    list of tuple
        ``(name, dp, sample)`` with ``sample(dp)`` returning a ParticleSet or FluidSet.

    Examples
    --------
    >>> [name for name, _, _ in cases(1e3)][:2]
    ['fill_box 1 m cube', 'fill_cylinder thesis jet d 37 mm x 0.5 m']
    """
    jet_volume = math.pi * 0.0185**2 * 0.5
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.1)
    wetted = klemetsen().wetted_surface()
    cup = double_cup(0.037).solid()
    profile = klemetsen().profile()
    profile_length = float(klemetsen().centreline().arc_length[-1])
    return [
        ("fill_box 1 m cube", (1.0 / target) ** (1 / 3),
         lambda dp: fill_box([0, 0, 0], [1, 1, 1], dp)),
        ("fill_cylinder thesis jet d 37 mm x 0.5 m", (jet_volume / target) ** (1 / 3),
         lambda dp: fill_cylinder([-0.05925, 0.6, 0.05], [0, -1, 0], 0.0185, 0.5, dp)),
        ("fill_mesh sphere r 0.1 m", (sphere.volume / target) ** (1 / 3),
         lambda dp: fill_mesh(sphere, dp)),
        ("boundary_particles_box 1 m tank, open top", 1.0 / round(math.sqrt(target / (5 * LAYERS))),
         lambda dp: boundary_particles_box([0, 0, 0], [1, 1, 1], dp, LAYERS)),
        ("boundary_particles_mesh Klemetsen wetted surface",
         math.sqrt(wetted.area * LAYERS / target),
         lambda dp: boundary_particles_mesh(wetted, dp, LAYERS)),
        ("boundary_particles_mesh double-cup solid d_j 37 mm",
         math.sqrt(cup.area * LAYERS / target),
         lambda dp: boundary_particles_mesh(cup, dp, LAYERS)),
        ("boundary_particles_polyline Klemetsen profile (2D)", profile_length * LAYERS / target,
         lambda dp: boundary_particles_polyline(profile, dp, LAYERS)),
    ]


def run(target):
    """Time every case once.

    Parameters
    ----------
    target : float
        Wanted number of particles per case.

    Returns
    -------
    list of dict
        ``case, dp_m, particles, wall_s, particles_per_s`` for each case.
    """
    results = []
    for name, dp, sample in cases(target):
        start = time.perf_counter()
        n = len(sample(dp).positions)
        wall = time.perf_counter() - start
        results.append({"case": name, "dp_m": dp, "particles": n, "wall_s": round(wall, 3),
                        "particles_per_s": round(n / wall)})
    return results


def main(argv=None):
    """Command-line entry point; prints a table or JSON lines."""
    parser = argparse.ArgumentParser(prog="python3 -m geometry.bench", description=__doc__)
    parser.add_argument("--particles", type=float, default=1e6, help="particles per case")
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    args = parser.parse_args(argv)
    for row in run(args.particles):
        if args.json:
            print(json.dumps(row), flush=True)
        else:
            print(f"{row['case']:<52} dp {row['dp_m'] * 1e3:8.4f} mm  {row['particles']:>9d}"
                  f"  {row['wall_s']:7.2f} s  {row['particles_per_s']:>10d} /s", flush=True)


if __name__ == "__main__":
    main()
