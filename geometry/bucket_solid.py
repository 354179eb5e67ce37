"""Solids and wetted surfaces of a :class:`~geometry.bucket.ThreeCylinderBucket` (manifold3d).

The wall section (the band between the wetted curve and its offset by the wall thickness) and the
cup cavity (the wetted curve closed by the line from the inlet edge to the lip) are 2D
cross-sections in the jet plane, extruded along z over the bucket length:

* open ends: the solid is the extruded wall section;
* closed ends: solid = (extruded wall section ∪ cavity) ∩ outer elliptic cylinder minus
  (extruded cavity ∩ inner elliptic cylinder); the elliptic cylinders (axis along y, plan outline
  in x–z) round the cups off and leave end walls of the wall thickness; the subtracted cavity
  reaches past the open side of the cup, so that no two faces of the boolean coincide;
* a splitter: the first cup, clipped just beyond x = 0, united with its mirror image about
  x = 0, with the groove between the backs of the two cups filled down to their lowest point.

manifold3d guarantees a manifold result; every solid is also checked to be watertight.
"""

import math

import manifold3d
import numpy as np
import trimesh

from geometry.errors import GeometryError
from geometry.mesh import from_manifold

#: Relative tolerance for recognising faces that lie on the cavity's open boundaries.
PLANE_TOLERANCE = 1e-7


def _section(points):
    """A closed polygon [m] in the x–y plane as a manifold3d cross-section (non-zero fill)."""
    return manifold3d.CrossSection([np.ascontiguousarray(points)], manifold3d.FillRule.NonZero)


def _extrude(section, length):
    """A cross-section extruded along z over ``length`` [m], centred on the plane z = 0."""
    return manifold3d.Manifold.extrude(section, length).translate((0.0, 0.0, -length / 2.0))


def _segments(radius, tolerance):
    """Number of facets around a circle of ``radius`` within ``tolerance``, a multiple of 4."""
    step = 2.0 * math.acos(1.0 - tolerance / radius)
    return 4 * max(math.ceil(2.0 * math.pi / step / 4.0), 4)


def _elliptic_cylinder(half_x, half_z, y_lo, y_hi, tolerance):
    """Solid elliptic cylinder with its axis along y, semi-axes half_x (x) and half_z (z)."""
    unit = manifold3d.Manifold.cylinder(
        1.0, 1.0, circular_segments=_segments(max(half_x, half_z), tolerance), center=True
    )
    # Scale to the ellipse, then turn the cylinder axis from z to y (a quarter turn about x).
    return (unit.scale((half_x, half_z, y_hi - y_lo)).rotate((90.0, 0.0, 0.0))
            .translate((0.0, (y_lo + y_hi) / 2.0, 0.0)))


def _wall_section(bucket, thickness):
    """The wall of the first cup, ``thickness`` [m] deep; for a splitter also the back that joins the two cups.

    Behind the splitter the backs of the two cups diverge; the back fills the groove between
    the splitter plane x = 0 and the back of the cup, down to its lowest point, so that the
    bucket has a solid root there as cast buckets do. It starts from the middle of the wall, so
    that it overlaps the wall instead of touching it along the back face.
    """
    t = thickness
    back_curve = bucket.cup_curve(t)
    wall = _section(np.vstack([bucket.cup_curve(), back_curve[::-1]]))
    if not bucket.splitter:
        return wall
    lowest = int(np.argmin(back_curve[:, 1]))
    middle = bucket.cup_curve(t / 2.0)[: lowest + 1]
    crossing = int(np.argmax(middle[:, 0] > 0.0))
    a, b = middle[crossing - 1], middle[crossing]
    on_plane = a + (b - a) * (-a[0] / (b[0] - a[0]))
    bottom = back_curve[lowest]
    back = np.vstack([on_plane, middle[crossing:], bottom, [0.0, bottom[1]]])
    return wall + _section(back)


#: Overlap of the two mirrored halves of a double cup across the splitter plane, as a fraction of
#: the width: halves that only touch may be left apart by the polygon clipper's rounding.
MIRROR_OVERLAP = 1e-6


def _both_cups(section, bucket):
    """The section of the first cup, or both cups for a splitter (clipped at x = 0, mirrored)."""
    if not bucket.splitter:
        return section
    reach = 4.0 * (bucket.width + bucket.length + bucket.inlet_radius)
    half = (manifold3d.CrossSection.square((reach, 2.0 * reach))
            .translate((-MIRROR_OVERLAP * bucket.width, -reach)))
    first = section ^ half
    return first + first.mirror((1.0, 0.0))


def _ellipses(bucket, thickness=None):
    """Outer and inner elliptic cylinders of a bucket with closed ends.

    The inner one, the cups' plan outline, is the design's (semi-axes B/2 + t/2 across and
    L/2 - t along, with t the bucket's wall thickness); the outer one lies ``thickness`` [m]
    (t if None) outside it, so that thicker end walls grow outwards and leave the cups alone.
    """
    t = bucket.wall_thickness
    thickness = t if thickness is None else thickness
    outer_curve = bucket.cup_curve(thickness)
    margin = bucket.width + thickness
    y_lo, y_hi = outer_curve[:, 1].min() - margin, bucket.cup_curve()[:, 1].max() + margin
    half_x = bucket.width / 2.0 + t / 2.0
    centre_x = 0.0 if bucket.splitter else bucket.inlet_edge_x + bucket.width / 2.0
    tol = bucket.chord_tolerance
    if bucket.end_shape == "ellipsoid":
        rim, depth = _rim_and_depth(bucket, half_x, centre_x)
        outer = _ellipsoid((half_x + thickness, depth + thickness, bucket.length / 2.0 - t + thickness), tol)
        inner = _ellipsoid((half_x, depth, bucket.length / 2.0 - t), tol)
        return outer.translate((centre_x, rim, 0.0)), inner.translate((centre_x, rim, 0.0))
    outer = _elliptic_cylinder(half_x + thickness, bucket.length / 2.0 - t + thickness, y_lo, y_hi, tol)
    inner = _elliptic_cylinder(half_x, bucket.length / 2.0 - t, y_lo, y_hi, tol)
    return outer.translate((centre_x, 0.0, 0.0)), inner.translate((centre_x, 0.0, 0.0))


#: Margin on the ellipsoidal end's depth over the least that holds the whole section at z = 0.
ELLIPSOID_DEPTH_MARGIN = 1.02


def _rim_and_depth(bucket, half_x, centre_x):
    """Height of the rim (the section's highest wetted point) [m] and the ellipsoid's semi-axis
    below it [m]: the least, times :data:`ELLIPSOID_DEPTH_MARGIN`, that holds every point of the
    wetted section (both cups) inside the ellipse of half-width ``half_x`` at the bucket's middle."""
    curve = bucket.profile() if bucket.splitter else bucket.cup_curve()
    rim = float(curve[:, 1].max())
    across = np.clip(((curve[:, 0] - centre_x) / half_x) ** 2, 0.0, 1.0 - 1e-12)
    return rim, ELLIPSOID_DEPTH_MARGIN * float(np.max((rim - curve[:, 1]) / np.sqrt(1.0 - across)))


def _ellipsoid(semi_axes, tolerance):
    """Solid ellipsoid centred on the origin with the given semi-axes (x, y, z) [m]."""
    unit = manifold3d.Manifold.sphere(1.0, circular_segments=_segments(max(semi_axes), tolerance))
    return unit.scale(tuple(float(a) for a in semi_axes))


def _check(solid, bucket, what):
    """The manifold ``solid`` as a trimesh, or a :class:`GeometryError` naming the ``what`` that
    could not be built or is not watertight (a boolean of impossible dimensions)."""
    if solid.status() != manifold3d.Error.NoError or solid.is_empty():
        raise GeometryError(f"could not build the {what} of this bucket "
                            f"({solid.status().name}); check its dimensions")
    mesh = from_manifold(solid)
    if not mesh.is_watertight:
        raise GeometryError(f"the {what} of this bucket is not watertight; check its dimensions")
    return mesh


def bucket_solid(bucket, thickness=None):
    """Watertight solid of a bucket.

    Parameters
    ----------
    bucket : ThreeCylinderBucket
        The bucket; lengths in metres.
    thickness : float, optional
        Thickness of the walls behind the wetted surface [m]; the bucket's ``wall_thickness`` if
        None. A thicker wall (the boundary layers of a coarse particle spacing) grows outwards
        everywhere, the end walls included: the cups the water wets are the design's whatever
        the thickness (:func:`wetted_surface`), and only the outer length grows, by twice the
        difference.

    Returns
    -------
    trimesh.Trimesh
        Closed, outward normals, in the bucket frame [m].

    Examples
    --------
    The open-ended Klemetsen bucket is its wall section, three annular sectors, times its length:

    >>> from geometry.bucket import klemetsen
    >>> b = klemetsen()
    >>> t = b.wall_thickness
    >>> area = sum(np.radians(a.end - a.start) * ((a.radius + t)**2 - a.radius**2) / 2
    ...            for a in b.arcs)
    >>> s = bucket_solid(b)
    >>> s.is_watertight, round(float(s.volume / (area * b.length)), 4)
    (True, 1.0)
    """
    thickness = bucket.wall_thickness if thickness is None else thickness
    if not thickness > 0.0:
        raise GeometryError(f"thickness = {thickness!r} m: a bucket wall must be thicker than zero")
    wall = _both_cups(_wall_section(bucket, thickness), bucket)
    if not bucket.closed_ends:
        return _check(_extrude(wall, bucket.length), bucket, "solid")
    cavity = _section(bucket.cup_curve())
    filled = _wall_section(bucket, thickness) + cavity
    outer, inner = _ellipses(bucket, thickness)
    # Extruded beyond the ellipses, so that the outer ellipse alone sets the length (an end face
    # tangent to it would leave slivers).
    reach = 2.0 * bucket.length
    solid = ((_extrude(_both_cups(filled, bucket), reach) ^ outer)
             - (_extrude(_both_cups(_cut_section(bucket), bucket), reach) ^ inner))
    return _check(solid, bucket, "solid")


def _cut_section(bucket):
    """The cavity extended past its open side, bounded there by the wall tangents at both ends.

    It meets the wall only along the wetted curve, which lies inside the filled cup, so that no
    face of the cut coincides with a face of the filled cup (coplanar faces leave slivers).
    """
    reach = 4.0 * (bucket.width + bucket.length + bucket.inlet_radius)
    d_lip, d_edge = np.radians(bucket.exit_angle), np.radians(bucket.inlet_angle)
    lip_ray = bucket.lip + reach * np.array([np.sin(d_lip), -np.cos(d_lip)])
    edge_ray = bucket.inlet_edge - reach * np.array([np.sin(d_edge), -np.cos(d_edge)])
    along = (bucket.lip - bucket.inlet_edge) / np.linalg.norm(bucket.lip - bucket.inlet_edge)
    top = (lip_ray + edge_ray) / 2.0 + 2.0 * reach * np.array([-along[1], along[0]])
    return _section(np.vstack([bucket.cup_curve(), lip_ray, top, edge_ray]))


def _on_line(points, a, b, scale):
    """Which points (x, y) lie on the line through a and b."""
    direction = (b - a) / np.linalg.norm(b - a)
    rel = points[..., :2] - a
    return np.abs(rel[..., 0] * direction[1] - rel[..., 1] * direction[0]) < PLANE_TOLERANCE * scale


def wetted_surface(bucket):
    """The surface the water wets: the inside of the cup(s), normals into the fluid.

    Parameters
    ----------
    bucket : ThreeCylinderBucket
        The bucket; lengths in metres.

    Returns
    -------
    trimesh.Trimesh
        Open surface in the bucket frame [m]; for a splitter the two cups share the splitter
        ridge. Sample it with :func:`geometry.particles.boundary_particles_mesh`.

    Examples
    --------
    The wetted area of the open-ended Klemetsen bucket is its centreline length times its length:

    >>> from geometry.bucket import klemetsen
    >>> b = klemetsen()
    >>> w = wetted_surface(b)
    >>> round(float(w.area / (b.centreline().arc_length[-1] * b.length)), 6)
    1.0
    """
    cavity = _extrude(_section(bucket.cup_curve()), bucket.length)
    if bucket.closed_ends:
        cavity = cavity ^ _ellipses(bucket)[1]
    mesh = _check(cavity, bucket, "cavity")
    scale = bucket.width + bucket.length
    corners = mesh.vertices[mesh.faces]
    opening = _on_line(corners, bucket.inlet_edge, bucket.lip, scale).all(axis=1)
    if not bucket.closed_ends:
        for end in (-bucket.length / 2.0, bucket.length / 2.0):
            opening |= (np.abs(corners[..., 2] - end) < PLANE_TOLERANCE * scale).all(axis=1)
    cup = trimesh.Trimesh(mesh.vertices, mesh.faces[~opening][:, ::-1], process=True)
    cup.remove_unreferenced_vertices()
    if bucket.splitter:
        mirrored = cup.copy()
        mirrored.apply_transform(np.diag([-1.0, 1.0, 1.0, 1.0]))
        cup = trimesh.util.concatenate([cup, mirrored])
        cup.merge_vertices()
    return cup
