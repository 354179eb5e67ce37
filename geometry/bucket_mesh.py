"""A bucket from a mesh: placed in the bucket frame, checked against the jet, read like a preset.

A user's bucket (STL, PLY or OBJ from CAD, :func:`geometry.mesh.load_mesh`) becomes a
:class:`MeshBucket` with :func:`bucket_from_mesh`, which the bucket cases use where they would use
a :class:`~geometry.bucket.ThreeCylinderBucket`: its lip, inlet edge (splitter tip), exit angle,
width and length are read from the mesh, its walls are sampled from the mesh.

**Placement.** A mesh is taken to be drawn in the bucket frame of :mod:`geometry.bucket` — what
``pelton geometry bucket --stl`` writes: x across the width (parallel to the runner axis, the
splitter plane x = 0), y against the jet (the jet travels along −y), z along the bucket length,
radially outwards, and the origin at the pitch-circle point on the jet axis (the jet axis is the
line x = z = 0). A mesh drawn otherwise is placed by three settings: ``jet_axis``, the mesh axis
along which the jet travels (default ``"-y"``), ``radial_axis``, the mesh axis pointing from the
runner axis out through the bucket (default ``"+z"``), and ``origin``, the mesh point that goes to
the pitch-circle point [m]. The runner axis, across the width, completes the right-handed frame.

**Checks**, each a one-line :class:`~geometry.errors.MeshError` naming the problem:

* inside out (the face normals point into the solid; not flipped silently, since the side the
  water wets is read from them), not watertight after repair (:func:`geometry.mesh.require_solid`);
* wrong size against the jet: the width across the jet outside :data:`WIDTH_OVER_JET_RANGE`;
* the jet missing the cup: rays of the jet's cross-section that meet no face, or meet the back
  of the bucket (a face whose normal points along the jet: a reversed ``jet_axis``).

**What is read from the mesh** in its jet plane z = 0 (the section of the solid, manifold3d's
slice): the wetted curve, walking from the jet's hit along the section outline to both sides
until the first convex corner sharper than :data:`LIP_CORNER` (a lip, an inlet edge) or until
the wall has turned the flow back on itself; the splitter, a ridge (a local top of the section)
where the jet's core meets it; the exit angle β, the deflection from the jet direction of the
last facet before the lip; and whether the mesh is symmetric about the splitter plane x = 0
(checked, within :data:`SYMMETRY_TOLERANCE` d_j, before a case may use it as a mirror).

**A whole runner** (z buckets and a hub) gives its bucket by its rotational symmetry
(:func:`bucket_from_runner`, :func:`geometry.runner.runner_symmetry`).

**Walls.** Boundary layers are sampled beneath the mesh with normals into the fluid, in 3D
(:func:`wall_particles`) and in the jet-plane section in 2D (:func:`section_walls`). Where the
wall is thinner than the layers, the band beneath the wetted surface is kept at the full depth,
as the presets' walls are thickened (:mod:`pelton_app.cases.bucket_scene`): the wetted surface is
unchanged, the back moves out.

References
----------
Z. Zhang (2016). Pelton Wheels: Fundamentals and Applications. Springer (bucket width 2.8-3.4 d_j).
"""

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from geometry.errors import MeshError
from geometry.mesh import inspect_mesh, require_solid, to_manifold

WIDTH_OVER_JET_RANGE = (2.0, 5.0)
"""Plausible bucket width across the jet over the jet diameter, B / d_j [-]: built buckets have
2.8-3.4 (Zhang 2016, ch. 2); the range leaves room for unusual designs and still refuses a file
read in the wrong unit (x 1000, x 25.4) or a jet twice too large or small."""

LIP_CORNER = 45.0
"""Sharpest convex turn of the section outline still taken as part of the wetted curve [deg]:
a lip or an inlet edge turns the outline by about 90 degrees onto the wall's end face, the
facets of a CAD export by a few degrees."""

SYMMETRY_TOLERANCE = 0.01
"""Largest distance of a mirrored vertex from the mesh, over d_j, for the mesh to count as
symmetric about the splitter plane x = 0 [-]: below a tenth of the finest spacing the cases use
(d_j / 40), so the mirror is invisible to the particles."""

BOTTOM_SPAN = 25.0
"""The cup bottom, whose circle centres the position angle θ: the wall within this angle of
horizontal [deg] (on the presets, inside the main arc: Klemetsen's runs from 56 to 120 degrees
of deflection, the double cup's from 40 to 131)."""

JET_RAYS = (0.25, 0.75)
"""Radii of the rays that test whether the jet meets the cup, over the jet radius [-]; eight rays
on each, one every 45 degrees (the axis itself may fall on the splitter's edge)."""

COLLINEAR = 1e-5
"""Distance from the line through its neighbours, over d_j, below which a vertex of the section
lies on a straight run [-]: the slice splits a facet where other faces of the mesh meet it, and
the pieces' directions carry the mesh's rounding; a facet end of a CAD export or a preset (chord
tolerance 1e-4 d_j) lies further off."""

_AXES = {"x": 0, "y": 1, "z": 2}


def axis_vector(text, key="axis"):
    """The unit vector of a signed axis name: ``"+x"``, ``"-y"``, ``"z"``.

    >>> axis_vector("-y").tolist(), axis_vector("z").tolist()
    ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0])
    """
    if not isinstance(text, str) or not text or text.lstrip("+-").lower() not in _AXES or len(text.lstrip("+-")) != 1 or len(text) > 2:
        raise MeshError(f"{key} = {text!r}: use a signed axis of the mesh, one of +x, -x, +y, -y, +z, -z")
    vector = np.zeros(3)
    vector[_AXES[text[-1].lower()]] = -1.0 if text.startswith("-") else 1.0
    return vector


def placement(jet_axis="-y", radial_axis="+z", origin=(0.0, 0.0, 0.0)):
    """The rigid transform from the mesh's coordinates to the bucket frame.

    Parameters
    ----------
    jet_axis : str, optional
        Mesh axis along which the jet travels (bucket −y).
    radial_axis : str, optional
        Mesh axis from the runner axis out through the bucket (bucket +z).
    origin : sequence of 3 float, optional
        Mesh point that goes to the pitch-circle point on the jet axis [m].

    Returns
    -------
    ndarray, shape (4, 4)
        Homogeneous transform, mesh point -> bucket-frame point.

    Examples
    --------
    A mesh drawn with the jet along +x and the bucket pointing along +y:

    >>> T = placement("+x", "+y", (0.1, 0.0, 0.0))
    >>> (T @ [0.1, 0.0, 0.0, 1.0]).tolist(), (T[:3, :3] @ [1.0, 0.0, 0.0]).tolist()
    ([0.0, 0.0, 0.0, 1.0], [0.0, -1.0, 0.0])
    """
    jet, radial = axis_vector(jet_axis, "jet_axis"), axis_vector(radial_axis, "radial_axis")
    if abs(jet @ radial) > 0.0:
        raise MeshError(f"jet_axis = {jet_axis!r} and radial_axis = {radial_axis!r} lie along one axis: they must be perpendicular")
    origin = np.asarray(origin, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise MeshError(f"origin = {origin.tolist()!r}: give the three coordinates of a point of the mesh")
    y, z = -jet, radial
    rotation = np.stack([np.cross(y, z), y, z])
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = -rotation @ origin
    return transform


@dataclass
class MeshBucket:
    """A bucket read from a mesh placed in the bucket frame (:func:`bucket_from_mesh`).

    Attributes
    ----------
    name : str
        The file name, for messages.
    solid : trimesh.Trimesh
        The placed, repaired, watertight solid [m].
    jet_diameter : float
        d_j [m], the jet the checks were made against.
    wetted_curve : ndarray, shape (M, 2)
        The wetted curve in the jet plane from its left end to its right end (x increasing, the
        fluid on the left) [m].
    rings : list of ndarray
        The outlines of the solid's section in the jet plane, the solid on their left [m].
    splitter : bool
        A double cup: the jet's core meets a ridge of the section.
    exit_angle : float
        β at the lip of the first cup (x > 0) [deg].
    exit_angle_other : float or None
        β at the other lip of a double cup [deg].
    inlet_angle : float
        Flow deflection at the inlet edge (the splitter's half-angle) [deg].
    lip, inlet_edge : ndarray, shape (2,)
        Lip of the first cup and its inlet edge (the splitter tip) in the jet plane [m].
    width : float
        Across the jet along the wetted curve: lip to lip, or inlet edge to lip [m].
    length : float
        Twice the largest distance of the solid from the jet plane [m] (the extent of a bucket
        centred on it).
    depth : float
        Depth of the first cup below the line from its inlet edge to its lip [m].
    symmetric : bool
        Symmetric about the splitter plane x = 0 within :data:`SYMMETRY_TOLERANCE` d_j.
    asymmetry : float
        Largest distance of a mirrored vertex from the mesh [m].
    repairs : list of str
        What the repair changed.
    placed : dict
        The placement used: ``jet_axis``, ``radial_axis``, ``origin_m``.
    orientation : str
        The placement in words.
    n_buckets : int or None
        The buckets of the whole runner the bucket was cut from (:func:`bucket_from_runner`).
    """

    name: str
    solid: trimesh.Trimesh
    jet_diameter: float
    wetted_curve: np.ndarray
    rings: list
    splitter: bool
    exit_angle: float
    exit_angle_other: float | None
    inlet_angle: float
    lip: np.ndarray
    inlet_edge: np.ndarray
    width: float
    length: float
    depth: float
    symmetric: bool
    asymmetry: float
    repairs: list = field(default_factory=list)
    placed: dict = field(default_factory=dict)
    orientation: str = ""
    n_buckets: int | None = None

    @property
    def first_cup(self):
        """The wetted curve of the first cup, from its inlet edge (the splitter tip) to its lip [m]."""
        start = int(np.argmin(np.linalg.norm(self.wetted_curve - self.inlet_edge, axis=1)))
        return self.wetted_curve[start:]

    @property
    def main_centre(self):
        """Centre of the circle through the first cup's bottom, the wall within :data:`BOTTOM_SPAN`
        of horizontal (least squares, Kåsa 1976) [m]: the main-arc centre of a three-cylinder
        bucket, the centre of the position angle θ."""
        cup = self.first_cup
        deflection = _deflections(cup)
        bottom = cup[np.abs(deflection - 90.0) <= BOTTOM_SPAN]
        if len(bottom) < 3:
            bottom = cup
        x, y = bottom[:, 0], bottom[:, 1]
        coeffs, *_ = np.linalg.lstsq(np.column_stack([x, y, np.ones_like(x)]), -(x**2 + y**2), rcond=None)
        return -0.5 * coeffs[:2]

    def position_angle(self, points):
        """Position angle θ of points about :attr:`main_centre` (:func:`geometry.bucket.position_angle`) [deg]."""
        from geometry.bucket import position_angle

        return position_angle(points, self.main_centre)

    def centreline(self):
        """The wetted curve of the first cup in the jet plane with θ, arc length, normals and the
        local radius of curvature (the circle through each vertex and its neighbours), as
        :meth:`geometry.bucket.ThreeCylinderBucket.centreline`.

        Returns
        -------
        geometry.bucket.Centreline
        """
        from geometry.bucket import Centreline

        xy = self.first_cup
        tangent = np.gradient(xy, axis=0)
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        normals = np.column_stack([-tangent[:, 1], tangent[:, 0], np.zeros(len(xy))])
        a, b, c = xy[:-2], xy[1:-1], xy[2:]
        cross = np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
        sides = np.linalg.norm(b - a, axis=1) * np.linalg.norm(c - b, axis=1) * np.linalg.norm(c - a, axis=1)
        straight = 1e3 * self.jet_diameter
        radius = np.minimum(np.where(cross > 0.0, sides / (2.0 * np.maximum(cross, 1e-300)), straight), straight)
        radius = np.concatenate([radius[:1], radius, radius[-1:]])
        arc_length = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))]
        return Centreline(np.column_stack([xy, np.zeros(len(xy))]), self.position_angle(xy), arc_length, normals, radius)

    def summary(self):
        """What the cases see of the mesh, SI units, for ``pelton geometry check --bucket``."""
        d = self.jet_diameter
        lo, hi = self.solid.bounds
        return {
            "bucket": self.name, "jet_diameter_m": d, "width_m": self.width, "width_over_jet": self.width / d,
            "length_m": self.length, "length_over_jet": self.length / d, "depth_m": self.depth, "depth_over_jet": self.depth / d,
            "splitter": self.splitter, "exit_angle_deg": self.exit_angle, "exit_angle_other_deg": self.exit_angle_other,
            "inlet_angle_deg": self.inlet_angle, "lip_m": self.lip.tolist(), "inlet_edge_m": self.inlet_edge.tolist(),
            "symmetric": self.symmetric, "asymmetry_m": self.asymmetry, "bounds_m": [lo.tolist(), hi.tolist()],
            "volume_m3": float(self.solid.volume), "faces": len(self.solid.faces), "orientation": self.orientation,
            "runner_buckets": self.n_buckets, "repairs": list(self.repairs),
        }


def bucket_from_mesh(mesh, jet_diameter, name="mesh", jet_axis="-y", radial_axis="+z", origin=(0.0, 0.0, 0.0)):
    """Place a bucket mesh, check it against the jet and read its features.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The mesh as read (:func:`geometry.mesh.load_mesh`) [m].
    jet_diameter : float
        Jet diameter d_j [m].
    name : str, optional
        How to call the mesh in messages (the file name).
    jet_axis, radial_axis, origin
        Its placement (:func:`placement`); ``origin`` in metres.

    Returns
    -------
    MeshBucket

    Raises
    ------
    MeshError
        One line naming the first problem: inside out, not watertight after repair, a width
        outside :data:`WIDTH_OVER_JET_RANGE` d_j, a jet that misses the cup or meets its back,
        no section in the jet plane, a single cup opening towards −x.

    Examples
    --------
    >>> from geometry.bucket import double_cup
    >>> b = bucket_from_mesh(double_cup().solid(), 0.037, "double-cup.stl")
    >>> b.splitter, b.symmetric, round(b.exit_angle, 1), round(b.width / 0.037, 3)
    (True, True, 165.0, 3.1)
    """
    if not (isinstance(jet_diameter, (int, float)) and math.isfinite(jet_diameter) and jet_diameter > 0.0):
        raise MeshError(f"jet diameter {jet_diameter!r}: must be a positive length in metres")
    d = float(jet_diameter)
    raw = inspect_mesh(mesh)
    if raw.volume_m3 is not None and raw.volume_m3 < 0.0:
        raise MeshError(f"{name}: inside out: the face normals point into the solid (volume {raw.volume_m3:.3g} m³); "
                        "export it with outward normals, or write a repaired copy with pelton geometry check FILE --repair FIXED.stl")
    solid, report = require_solid(mesh, name)
    solid = solid.copy()
    solid.apply_transform(placement(jet_axis, radial_axis, origin))
    placed = {"jet_axis": jet_axis, "radial_axis": radial_axis, "origin_m": [float(v) for v in origin]}
    lo, hi = solid.bounds
    across = float(hi[0] - lo[0])
    low, high = WIDTH_OVER_JET_RANGE
    if not low * d <= across <= high * d:
        raise MeshError(f"{name}: wrong size against the jet: {across:.4g} m across the jet (bucket x) is {across / d:.3g} d_j for d_j = {d:g} m; "
                        f"a Pelton bucket is {low:g}-{high:g} d_j wide (built ones 2.8-3.4): check geometry.units, jet.diameter and the placement")
    _check_jet_meets_cup(solid, d, name)
    rings = [np.asarray(p, dtype=float) for p in to_manifold(solid).slice(0.0).to_polygons()]
    rings = [r for r in rings if len(r) >= 3]
    if not rings:
        raise MeshError(f"{name}: the jet plane z = 0 does not cut the bucket: check geometry.origin")
    wetted, ridge = _wetted_curve(rings, d, name)
    splitter = ridge is not None
    if splitter:
        tip = int(ridge)
        exit_right, exit_left = _end_angle(wetted[tip:]), _end_angle(wetted[: tip + 1][::-1] * [-1.0, 1.0])
        inlet = _start_angle(wetted[tip:])
        edge = wetted[tip]
    else:
        start, end = _start_angle(wetted), _end_angle(wetted)
        if start > end:
            raise MeshError(f"{name}: a single cup must open towards +x (its lip on the +x side, as the preset klemetsen): "
                            "turn it with geometry.radial_axis reversed")
        tip, exit_right, exit_left, inlet, edge = 0, end, None, start, wetted[0]
    lip = wetted[-1]
    chord = (lip - edge) / np.linalg.norm(lip - edge)
    away = wetted[tip:] - edge
    depth = float(np.max(np.abs(away[:, 0] * chord[1] - away[:, 1] * chord[0])))
    asymmetry = mirror_distance(solid, 0)
    length = 2.0 * float(np.max(np.abs(solid.bounds[:, 2])))
    orientation = (f"jet along {jet_axis} of the file, bucket length (radially out) along {radial_axis}, "
                   f"pitch-circle point at {placed['origin_m']} m of the file")
    return MeshBucket(name=name, solid=solid, jet_diameter=d, wetted_curve=wetted, rings=rings, splitter=splitter,
                      exit_angle=exit_right, exit_angle_other=exit_left, inlet_angle=inlet, lip=lip.copy(), inlet_edge=edge.copy(),
                      width=float(wetted[-1, 0] - wetted[0, 0]), length=length, depth=depth,
                      symmetric=asymmetry <= SYMMETRY_TOLERANCE * d, asymmetry=asymmetry, repairs=list(report.repairs), placed=placed,
                      orientation=orientation)


def bucket_from_runner(mesh, jet_diameter, pitch_diameter, name="mesh", symmetry=None):
    """One bucket of a whole-runner mesh (z buckets and a hub), found by its rotational symmetry.

    The runner's axis and bucket count come from :func:`geometry.runner.runner_symmetry`; bucket 0
    (its sector outside the hub, :func:`geometry.runner.bucket_of_runner`) goes into the bucket
    frame with its surface's centroid on the radial line z (a turn about the runner axis, which
    the rotating cases' start, scanned clear of the jet, absorbs), the runner axis through
    (0, 0, −D/2), turned over when its cups open the other way round the axis; then it is read as
    :func:`bucket_from_mesh` reads a bucket.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The runner as read [m].
    jet_diameter, pitch_diameter : float
        d_j and the pitch diameter D the jet axis is tangent to [m].
    name : str, optional
        The file name, for messages.
    symmetry : geometry.runner.RunnerSymmetry, optional
        Its symmetry, if already found.

    Returns
    -------
    MeshBucket
        With ``n_buckets`` the runner's z.

    Raises
    ------
    MeshError
        As :func:`bucket_from_mesh`, or for a mesh without the z-fold symmetry of a runner.
    """
    from geometry.runner import bucket_of_runner, runner_symmetry

    raw = inspect_mesh(mesh)
    if raw.volume_m3 is not None and raw.volume_m3 < 0.0:
        raise MeshError(f"{name}: inside out: the face normals point into the solid (volume {raw.volume_m3:.3g} m³)")
    solid, _ = require_solid(mesh, name)
    symmetry = runner_symmetry(solid) if symmetry is None else symmetry
    if symmetry is None:
        raise MeshError(f"{name}: no rotational symmetry of a runner (z >= 3 identical buckets about one axis)")
    first = None
    for reverse in (False, True):
        try:
            bucket = bucket_from_mesh(bucket_of_runner(solid, symmetry, pitch_diameter, reverse), jet_diameter, name)
        except MeshError as exc:
            first = first or exc
            continue
        bucket.n_buckets = symmetry.n_buckets
        axis = (-1.0 if reverse else 1.0) * symmetry.frame[2]
        bucket.orientation = (f"a whole runner of {symmetry.n_buckets} buckets (rotational symmetry): runner axis along "
                              f"{np.round(axis, 4).tolist()} through {np.round(symmetry.centre, 6).tolist()} m of the file, hub radius "
                              f"{symmetry.hub_radius:.4g} m, bucket 0 on the radial line of its centroid, pitch diameter {pitch_diameter:g} m")
        bucket.placed = {"runner_axis": axis.tolist(), "runner_centre_m": symmetry.centre.tolist(), "pitch_diameter_m": float(pitch_diameter)}
        return bucket
    raise first


def _check_jet_meets_cup(solid, d, name):
    """Refuse a placed bucket that the jet's rays miss, or whose back they meet first."""
    angles = np.radians(np.arange(0.0, 360.0, 45.0))
    offsets = np.concatenate([f * 0.5 * d * np.stack([np.cos(angles), np.sin(angles)], axis=1) for f in JET_RAYS])
    top = float(solid.bounds[1, 1]) + d
    origins = np.column_stack([offsets[:, 0], np.full(len(offsets), top), offsets[:, 1]])
    directions = np.tile([0.0, -1.0, 0.0], (len(origins), 1))
    faces, rays, points = solid.ray.intersects_id(origins, directions, multiple_hits=False, return_locations=True)
    missed = sorted(set(range(len(origins))) - set(rays.tolist()))
    if missed:
        x, z = offsets[missed[0]]
        raise MeshError(f"{name}: the jet misses the cup: its ray at (x, z) = ({1e3 * x:.3g}, {1e3 * z:.3g}) mm, {len(missed)} of {len(origins)} "
                        "across the jet, meets no face (the jet runs along -y on x = z = 0 of the placed bucket): place the mesh with "
                        "geometry.origin, jet_axis and radial_axis (pelton geometry check FILE --bucket)")
    back = solid.face_normals[faces][:, 1] < 0.0
    if back.any():
        raise MeshError(f"{name}: the jet meets the back of the bucket: {int(back.sum())} of {len(origins)} rays across the jet first meet a face "
                        "that faces away from it: is geometry.jet_axis reversed?")


def _turns(ring):
    """Turn of a closed outline at each vertex, positive to the left (convex for the solid on the left) [deg]."""
    incoming = ring - np.roll(ring, 1, axis=0)
    outgoing = np.roll(ring, -1, axis=0) - ring
    cross = incoming[:, 0] * outgoing[:, 1] - incoming[:, 1] * outgoing[:, 0]
    return np.degrees(np.arctan2(cross, np.einsum("ij,ij->i", incoming, outgoing)))


def _deflections(curve):
    """Flow deflection from the jet direction (−y) along a curve walked in +x, at each vertex [deg]:
    that of the segment leaving it (the last vertex: that of the segment reaching it), unwrapped."""
    t = np.diff(curve, axis=0)
    angle = np.unwrap(np.arctan2(t[:, 0], -t[:, 1]))
    return np.degrees(np.append(angle, angle[-1]))


def _end_angle(curve):
    """Flow deflection at the last vertex of a curve walked in +x [deg]: the last facet's, plus
    half the turn between the last two facets (the tangent at the end of an evenly faceted arc)."""
    d = _deflections(curve)[:-1]
    return float(d[-1] + 0.5 * (d[-1] - d[-2])) if len(d) > 1 else float(d[-1])


def _start_angle(curve):
    """Flow deflection at the first vertex of a curve walked in +x [deg] (as :func:`_end_angle`)."""
    d = _deflections(curve)[:-1]
    return float(d[0] - 0.5 * (d[1] - d[0])) if len(d) > 1 else float(d[0])


def _walk(ring, start, step, turns):
    """Vertices from ``start`` along the ring in direction ``step`` (+1 or -1) up to the first
    convex corner of the solid sharper than :data:`LIP_CORNER` (``turns`` > 0, whichever way it
    is walked)."""
    n = len(ring)
    path = [start]
    k = start
    for _ in range(n - 1):
        k = (k + step) % n
        path.append(k)
        if turns[k] > LIP_CORNER:
            break
    return path


def _facet_ends(curve, tolerance):
    """The curve without the vertices that lie within ``tolerance`` [m] of the line from the last
    vertex kept to the next one."""
    kept = [0]
    for i in range(1, len(curve) - 1):
        a, b, p = curve[kept[-1]], curve[i + 1], curve[i]
        chord = b - a
        off = abs(chord[0] * (p[1] - a[1]) - chord[1] * (p[0] - a[0])) / max(np.linalg.norm(chord), 1e-300)
        if off > tolerance:
            kept.append(i)
    kept.append(len(curve) - 1)
    return curve[kept]


def _trim_past_reversal(curve):
    """The curve (walked in +x) up to where the wall has turned the flow back on itself, a
    deflection past 180 degrees (a rounded lip running on onto the back)."""
    past = np.flatnonzero(_deflections(curve)[:-1] > 180.0 + 1e-9)
    return curve if not len(past) else curve[: past[0] + 1]


def _wetted_curve(rings, d, name):
    """The wetted curve (x increasing, fluid on the left) and the index of the splitter ridge in it (or None)."""
    points = np.concatenate(rings)
    owner = np.concatenate([np.full(len(r), i) for i, r in enumerate(rings)])
    index = np.concatenate([np.arange(len(r)) for r in rings])
    core = np.flatnonzero(np.abs(points[:, 0]) < 0.25 * d)
    if not len(core):
        raise MeshError(f"{name}: the section in the jet plane has no wall under the jet's core (|x| < d_j/4): check geometry.origin")
    top = core[np.argmax(points[core, 1])]
    ring, start = rings[owner[top]], index[top]
    turns = _turns(ring)
    ridge = turns[start] > LIP_CORNER and all(ring[(start + s) % len(ring), 1] < ring[start, 1] for s in (-1, 1))
    if not ridge:
        # a single cup: start where the jet axis x = 0 meets the wall from above
        start = _hit_from_above(ring, 0.0)
        if start is None:
            raise MeshError(f"{name}: the jet axis x = 0 meets no wall in the jet plane: check geometry.origin")
    forward, backward = _walk(ring, start, 1, turns), _walk(ring, start, -1, turns)
    curve = ring[backward[::-1] + forward[1:]]
    if curve[0, 0] > curve[-1, 0]:
        curve = curve[::-1]
    keep = np.r_[True, np.linalg.norm(np.diff(curve, axis=0), axis=1) > 0.0]
    curve = curve[keep]
    curve = _facet_ends(curve, COLLINEAR * d)
    pivot = int(np.argmin(np.abs(curve[:, 0] - ring[start, 0]) + np.abs(curve[:, 1] - ring[start, 1])))
    right = _trim_past_reversal(curve[pivot:])
    left = _trim_past_reversal(curve[: pivot + 1][::-1] * [-1.0, 1.0])[::-1] * [-1.0, 1.0] if ridge else curve[: pivot + 1]
    curve = np.vstack([left[:-1], right])
    if len(curve) < 3 or not curve[0, 0] < 0.0 < curve[-1, 0]:
        raise MeshError(f"{name}: no cup under the jet: the wall the jet meets in the jet plane does not reach across its axis")
    if not _turns_the_jet(curve):
        raise MeshError(f"{name}: the jet meets the back of the bucket in the jet plane: is geometry.jet_axis reversed?")
    return curve, (len(left) - 1 if ridge else None)


def _turns_the_jet(curve):
    """Whether a curve walked in +x turns the flow on the whole the way a cup does (its total
    turn positive: concave from above), not the way the back of a bucket would."""
    return float(np.sum(np.diff(_deflections(curve))[:-1])) > 0.0


def _hit_from_above(ring, x):
    """Index of the ring vertex that starts the highest segment crossed by the vertical line at x, or None."""
    a, b = ring, np.roll(ring, -1, axis=0)
    crosses = (a[:, 0] - x) * (b[:, 0] - x) <= 0.0
    crosses &= a[:, 0] != b[:, 0]
    if not crosses.any():
        return None
    k = np.flatnonzero(crosses)
    y = a[k, 1] + (b[k, 1] - a[k, 1]) * (x - a[k, 0]) / (b[k, 0] - a[k, 0])
    return int(k[np.argmax(y)])


def mirror_distance(solid, axis=0):
    """Largest distance of the mirror images of a solid's vertices, about the plane through the
    origin normal to ``axis``, from its surface [m]: zero for a solid symmetric about it."""
    flip = np.ones(3)
    flip[axis] = -1.0
    mirrored = solid.vertices * flip
    _, distance, _ = trimesh.proximity.closest_point(solid, mirrored)
    return float(distance.max())


def wetted_faces(solid):
    """Which faces of a placed bucket the water wets, its rim (lips, end walls' tops) excluded.

    A face is wetted when the ray from it along its outward normal meets the bucket again (it
    faces a concavity: the cup, the inside of an end wall) or rises through the bucket's opening
    (it reaches the top of the bucket within its extents in x and z), and it lies inside the
    convex hull: the back and the outside of the end walls face away from both, the rim lies on
    the hull.

    Parameters
    ----------
    solid : trimesh.Trimesh
        Watertight bucket in the bucket frame [m].

    Returns
    -------
    ndarray of bool, shape (F,)
    """
    normals = solid.face_normals
    scale = float(np.linalg.norm(solid.extents))
    origins = solid.triangles_center + 1e-5 * scale * normals  # clear of the face itself, which the ray test finds at 1e-6
    hits = solid.ray.intersects_any(origins, normals)
    lo, hi = solid.bounds
    rising = normals[:, 1] > 0.0
    travel = np.where(rising, (hi[1] - origins[:, 1]) / np.where(rising, normals[:, 1], 1.0), 0.0)
    reached = origins + travel[:, None] * normals
    through = rising & (reached[:, 0] >= lo[0]) & (reached[:, 0] <= hi[0]) & (reached[:, 2] >= lo[2]) & (reached[:, 2] <= hi[2])
    _, off_hull, _ = trimesh.proximity.closest_point(solid.convex_hull, solid.triangles_center)
    return (hits | through) & (off_hull > 1e-6 * scale)


def section_walls(bucket, dp, layers):
    """2D boundary particles of the bucket's section in the jet plane.

    The layers beneath the outline of the solid's section, and beneath the wetted curve at the
    full depth ``layers`` dp where the wall is thinner (the back moves out, the wetted curve
    stays); the particles within ``layers`` dp beneath the wetted curve take its normals.

    Parameters
    ----------
    bucket : MeshBucket
    dp : float
        Particle spacing [m].
    layers : int
        Layers beneath the wall.

    Returns
    -------
    geometry.particles.ParticleSet
        Positions (N, 2) [m], normals into the fluid, volumes dp² [m²].
    """
    from geometry.particles import boundary_particles_polyline, lattice_union

    walls = None
    for ring in bucket.rings:
        ps = boundary_particles_polyline(ring, dp, layers, closed=True, fluid_side="right")
        walls = ps if walls is None else lattice_union(walls, ps, dp)
    return lattice_union(boundary_particles_polyline(bucket.wetted_curve, dp, layers, closed=False, fluid_side="left"), walls, dp)


def wall_particles(bucket, dp, layers):
    """3D boundary particles of the bucket: the layers inside the solid, and beneath its wetted
    faces (:func:`wetted_faces`) at the full depth ``layers`` dp where the wall is thinner; the
    particles within ``layers`` dp beneath the wetted faces take their normals.

    Parameters
    ----------
    bucket : MeshBucket
    dp : float
        Particle spacing [m].
    layers : int
        Layers beneath the wall.

    Returns
    -------
    geometry.particles.ParticleSet
        Positions (N, 3) [m], normals into the fluid, volumes dp³ [m³].
    """
    from geometry.particles import boundary_particles_mesh, lattice_union

    solid = bucket.solid
    inside = boundary_particles_mesh(solid, dp, layers, fluid_side="front")
    wet = wetted_faces(solid)
    skin = trimesh.Trimesh(solid.vertices, solid.faces[wet], process=False)
    return lattice_union(boundary_particles_mesh(skin, dp, layers, fluid_side="front"), inside, dp)
