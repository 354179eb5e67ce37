"""Particles of the bucket cases: a bucket section or its extrusion, a jet through a real inlet.

Everything is in the bucket frame of :mod:`geometry.bucket`: x across the width, the jet along
−y on the axis x = 0 (z = 0 in 3D), z along the bucket length, the centreline in the plane z = 0.

* :func:`section_walls` fills the section of the bucket's wall — the wetted curve, the lip, the
  back of the wall and the inlet edge, one closed contour — with boundary layers beneath each
  face (:func:`geometry.particles.boundary_particles_polyline`): the 2D bucket. Water that
  spills over the inlet edge or the lip meets a wall with a surface there too, not the inside
  of a band. The wall is made at least as thick as the kernel's support (``layers`` spacings),
  so at coarse spacings it is thicker than the bucket's own 8 mm; the wetted curve is unchanged;
* :func:`extruded_walls` repeats the section along z over the bucket length: the 3D Klemetsen
  bucket, which is a section extruded with open ends (thesis §6.1.2, "a simplified 2D model of
  a Pelton bucket");
* :func:`jet` makes the inlet and the pre-filled column of the jet: the buffer lattice of
  :func:`sph.inlets.inlet_buffer` continued downstream, each particle at the speed of the
  profile at its radius, so that the jet enters with the measured profile from the first step.
"""

from __future__ import annotations

import math

import numpy as np

WALL_SETTINGS = {"wall_viscosity": 0.0, "wall_suction": "wall_pressure_floored", "penetration_allowance": 10}
"""The :class:`sph.Physics` wall settings of every bucket case.

* ``wall_viscosity = 0``: free-slip for the artificial viscosity. At these resolutions it acts as
  a viscosity of alpha h c0 / 8 (Monaghan 2005), a Reynolds number of order 100 on the film;
  against the wall it grew a slow layer a third of the film thick that turned the jet short of
  the lip, where the real bucket flow, at Reynolds numbers of 10^5-10^6, loses 1-2 % to friction
  (Zhang 2016);
* ``wall_suction = "wall_pressure_floored"``: the walls push but never pull, so a sheet leaves a lip at zero
  pressure instead of wrapping round it by suction (ρ/ρ0 fell to 0.68 there on the 3D bucket);
* ``penetration_allowance = 10``: the open ends and the inlet edge shed single particles into
  the wall at coarse spacings; the worst count is reported as ``penetration_worst``.
"""


def mesh_bucket(stl, jet_diameter, units="m", jet_axis="-y", radial_axis="+z", origin=None, pitch_diameter=None):
    """A bucket case's bucket from a mesh file, placed and checked against the jet.

    A file of one bucket is placed by ``jet_axis``, ``radial_axis`` and ``origin``
    (:func:`geometry.bucket_mesh.bucket_from_mesh`); a whole runner (z buckets and a hub, found
    by its rotational symmetry, :func:`geometry.runner.runner_symmetry`) by its own axis and the
    ``pitch_diameter`` (:func:`geometry.bucket_mesh.bucket_from_runner`).

    Parameters
    ----------
    stl : str or pathlib.Path
        STL, PLY or OBJ file.
    jet_diameter : float
        d_j [m].
    units : {"m", "mm"}, optional
        Length unit of the file.
    jet_axis, radial_axis : str, optional
        Axes of the file along which the jet travels and from the runner axis out through the
        bucket (:func:`geometry.bucket_mesh.placement`).
    origin : sequence of 3 float, optional
        Point of the file, in ``units``, on the pitch circle where the jet axis touches it (the
        file's origin if None).
    pitch_diameter : float, optional
        D [m], for a whole runner; a case without one (the static bucket) refuses a runner.

    Returns
    -------
    geometry.bucket_mesh.MeshBucket
        ``n_buckets`` set for a runner.

    Raises
    ------
    pelton_app.cases.result.VerifyInputError
        ``geometry.stl: FILE: ...``, one line naming what keeps the mesh from being a bucket
        under the jet.
    """
    from pathlib import Path

    from geometry.bucket_mesh import bucket_from_mesh
    from geometry.errors import GeometryError
    from geometry.mesh import UNITS, load_mesh

    from pelton_app.cases.result import VerifyInputError

    if units not in UNITS:
        raise VerifyInputError(f"stl_units = {units!r}: use one of {', '.join(UNITS)}")
    from geometry.bucket_mesh import bucket_from_runner
    from geometry.runner import runner_symmetry

    shift = np.zeros(3) if origin is None else np.asarray(origin, dtype=float) * UNITS[units]
    name = Path(stl).name
    try:
        mesh = load_mesh(stl, units)
        symmetry = runner_symmetry(mesh) if mesh.is_watertight and mesh.volume > 0.0 else None
        if symmetry is None:
            return bucket_from_mesh(mesh, jet_diameter, name, jet_axis, radial_axis, shift)
        if pitch_diameter is None:
            raise VerifyInputError(f"geometry.stl: {name} is a whole runner of {symmetry.n_buckets} buckets: this case takes one bucket "
                                   "(run bucket-rotating or runner, or give a file of one bucket)")
        if origin is not None or (jet_axis, radial_axis) != ("-y", "+z"):
            raise VerifyInputError(f"geometry.stl: {name} is a whole runner of {symmetry.n_buckets} buckets, placed by its own axis: "
                                   "leave out geometry.origin, jet_axis and radial_axis (they place one bucket)")
        return bucket_from_runner(mesh, jet_diameter, pitch_diameter, name, symmetry)
    except GeometryError as exc:
        raise VerifyInputError(f"geometry.stl: {exc}") from None


def mesh_settings(stl, units, jet_axis, radial_axis, origin):
    """The mesh keywords of a bucket case that a run records (none without a mesh)."""
    if stl is None:
        return {}
    settings = {"stl": str(stl), "stl_units": units, "stl_jet_axis": jet_axis, "stl_radial_axis": radial_axis}
    if origin is not None:
        settings["stl_origin"] = [float(v) for v in origin]
    return settings


def section_walls(bucket, dp, layers):
    """Boundary particles of the section of a bucket's wall (2D: one cup, or both and the splitter).

    A bucket read from a mesh has the section of its solid in the jet plane
    (:func:`geometry.bucket_mesh.section_walls`, thickened beneath the wetted curve in the same
    way).

    Parameters
    ----------
    bucket : geometry.bucket.ThreeCylinderBucket or geometry.bucket_mesh.MeshBucket
        The bucket.
    dp : float
        Particle spacing [m].
    layers : int
        Layers beneath the wetted curve.

    Returns
    -------
    geometry.particles.ParticleSet
        Positions (N, 2) [m], normals into the fluid (those within ``layers`` dp beneath the
        wetted curve its own, the rest their nearest face's), volumes [m^2].
    """
    import dataclasses

    from geometry import bucket_mesh
    from geometry.particles import boundary_particles_polyline, lattice_union

    if isinstance(bucket, bucket_mesh.MeshBucket):
        return bucket_mesh.section_walls(bucket, dp, layers)
    thick = dataclasses.replace(bucket, wall_thickness=max(bucket.wall_thickness, layers * dp))
    back = thick.cup_curve(thick.wall_thickness)
    if not thick.splitter:
        wetted = thick.cup_curve()
        outline = np.vstack([wetted, back[::-1]])
    else:
        # both cups and the solid splitter between them: the wetted profile from lip to lip, then
        # the backs of the two cups from the right lip to the splitter plane and on to the left lip
        wetted = thick.profile()
        right = back[back[:, 0] >= 0.0]
        outline = np.vstack([wetted, right[::-1], right * np.array([-1.0, 1.0])])
    solid = boundary_particles_polyline(outline, dp, layers, closed=True, fluid_side="left")
    # the rows the water in the cup reaches face it, where the back or the splitter's root is nearer
    return lattice_union(boundary_particles_polyline(wetted, dp, layers, closed=False, fluid_side="left"), solid, dp)


def body_walls(bucket, dp, layers):
    """3D boundary particles of a bucket's solid, the wall at least ``layers`` spacings thick.

    A preset's wall is thickened to the layers outwards, its end walls too, so that the cups the
    water wets are the design's at every spacing (:func:`geometry.bucket_solid.bucket_solid`);
    a mesh's layers reach the full depth beneath its wetted faces
    (:func:`geometry.bucket_mesh.wall_particles`).

    Parameters
    ----------
    bucket : geometry.bucket.ThreeCylinderBucket or geometry.bucket_mesh.MeshBucket
        The bucket, in the bucket frame.
    dp : float
        Particle spacing [m].
    layers : int
        Layers beneath the wall.

    Returns
    -------
    geometry.particles.ParticleSet
        Positions (N, 3) [m], normals into the fluid, volumes dp³ [m³].
    """

    from geometry import bucket_mesh
    from geometry.particles import boundary_particles_mesh, lattice_union

    if isinstance(bucket, bucket_mesh.MeshBucket):
        return bucket_mesh.wall_particles(bucket, dp, layers)
    solid = boundary_particles_mesh(bucket.solid(max(bucket.wall_thickness, layers * dp)), dp, layers, fluid_side="front")
    # the rows the water in the cups reaches face it, where a back face is nearer
    return lattice_union(boundary_particles_mesh(bucket.wetted_surface(), dp, layers, fluid_side="front"), solid, dp)


def extruded_walls(bucket, dp, layers, half=False):
    """The section's boundary particles repeated along z over the bucket length (3D).

    Parameters
    ----------
    bucket, dp, layers
        As for :func:`section_walls`.
    half : bool, optional
        Only the half z > 0, for a symmetry plane at z = 0 (:mod:`sph.mirror`): the layers at
        z = (k + 1/2) dp over the whole spacings that fit in half the length, the mirror images
        of which are the other half. Where the whole length holds an even number of spacings
        this is the same lattice as the whole bucket's.

    Returns
    -------
    positions : numpy.ndarray, shape (N, 3)
        [m], z at (k + 1/2) dp - length / 2 over the whole spacings that fit in the length.
    normals : numpy.ndarray, shape (N, 3)
        Unit normals into the fluid (no z component).
    volumes : numpy.ndarray, shape (N,)
        dp^3 [m^3].
    """
    ps = section_walls(bucket, dp, layers)
    if half:
        z = (np.arange(max(int(math.floor(0.5 * bucket.length / dp + 1e-9)), 1)) + 0.5) * dp
    else:
        n = max(int(math.floor(bucket.length / dp + 1e-9)), 1)
        z = (np.arange(n) + 0.5) * dp - 0.5 * n * dp
    n = len(z)
    m = len(ps.positions)
    positions = np.column_stack([np.tile(ps.positions, (n, 1)), np.repeat(z, m)])
    normals = np.column_stack([np.tile(ps.normals, (n, 1)), np.zeros(n * m)])
    return positions, normals, np.full(n * m, dp**3)


def jet(dim, dp, diameter, profile, plane_y, front_y, ramp=0.0, axis_x=0.0, mirror=None):
    """The jet along −y on the axis x = ``axis_x``: its inlet at height ``plane_y`` and a column below it.

    Parameters
    ----------
    dim : {2, 3}
        Space dimension.
    dp : float
        Particle spacing [m].
    diameter : float
        Jet diameter d_j (slot width in 2D) [m].
    profile : sph.Profile
        Velocity profile V(r) [m/s].
    plane_y : float
        Height of the inlet plane [m].
    front_y : float
        Height of the front of the pre-filled column (at most ``plane_y``) [m].
    ramp : float, optional
        Ramp-up time of the inlet speed [s].
    axis_x : float, optional
        x of the jet axis [m].
    mirror : tuple, optional
        (axis, coordinate) of a symmetry plane through the jet axis: the column's half on its
        high side (:func:`sph.inlets.inlet_buffer`).

    Returns
    -------
    inlet : sph.Inlet
    positions : numpy.ndarray, shape (N, dim)
        Column particles [m].
    velocities : numpy.ndarray, shape (N, dim)
        Their velocities, V(r) along −y [m/s].
    volumes : numpy.ndarray, shape (N,)
        Their volumes (the inlet's site volume) [m^dim].
    """
    from sph import Inlet
    from sph.inlets import inlet_buffer

    down = np.zeros(dim)
    down[1] = -1.0
    centre = np.zeros(dim)
    centre[:2] = axis_x, plane_y
    inlet = Inlet(centre=tuple(centre), direction=tuple(down), diameter=diameter, profile=profile, ramp=ramp)
    layers = int(round((plane_y - front_y) / dp))
    if layers <= 0:
        return inlet, np.empty((0, dim)), np.empty((0, dim)), np.empty(0)
    front_centre = centre.copy()
    front_centre[1] = front_y
    front = Inlet(centre=tuple(front_centre), direction=tuple(down), diameter=diameter, profile=profile)
    # the buffer of an inlet at the front, stacked upstream: the column up to the inlet plane
    column, radii, site_volume = inlet_buffer(front, dim, dp, layers, mirror)
    speed = profile(radii) if ramp == 0.0 else np.zeros(len(radii))
    return inlet, column[:, :dim], speed[:, None] * down[None, :], np.full(len(column), site_volume)


def momentum_flux(profile, diameter, dim, rho):
    """Momentum flux of a jet, rho ∫ V² dA [N] (3D) or [N/m] (2D).

    Examples
    --------
    >>> from sph import Profile
    >>> round(momentum_flux(Profile.uniform(2.0), 0.1, 2, 1000.0), 6)
    400.0
    """
    radius = 0.5 * diameter
    r = np.linspace(0.0, radius, 20001)
    v2 = np.asarray(profile(r)) ** 2
    if dim == 2:
        return float(2.0 * rho * np.trapezoid(v2, r))
    return float(2.0 * math.pi * rho * np.trapezoid(v2 * r, r))


def surface_layer(positions, curve, dp):
    """Mask of the wall particles of the surface layer: within one spacing of the wetted curve.

    Parameters
    ----------
    positions : array_like, shape (N, 2) or (N, 3)
        Wall particles; only x and y are used [m].
    curve : array_like, shape (M, 2)
        The wetted curve [m].
    dp : float
        Particle spacing [m].
    """
    from analysis.wall_pressure import particles_along_curve

    xy = np.asarray(positions, dtype=float)[:, :2]
    near = particles_along_curve(xy, curve, np.arange(len(curve), dtype=float), dp)
    mask = np.zeros(len(xy), dtype=bool)
    mask[near.index] = True
    return mask


__all__ = ["body_walls", "extruded_walls", "jet", "mesh_bucket", "mesh_settings", "momentum_flux", "section_walls", "surface_layer"]
