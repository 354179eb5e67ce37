"""The three-cylinder Pelton bucket: named dimensions, its section, centreline and presets.

The bucket section is the curve that turns the jet: three circular arcs ("three cylinder shapes
at three different origins", Furnes 2013 §6.1.2, after Klemetsen 2010) joined with a common
tangent, so that the wall direction turns smoothly from the inlet edge to the lip:

* the **inlet** arc starts at the inlet edge (the splitter tip of a double cup), where the wall
  runs at ``inlet_angle`` to the jet, and turns the wall by ``inlet_turn``;
* the **main** arc is the bottom of the cup, where the pressure taps of Klemetsen lie;
* the **outlet** arc ends at the lip, where the wall has turned the flow by ``exit_angle``
  from the jet direction (β of the Euler theory, eq. 3.1.4 of the thesis).

Given the three radii, the inlet turn and the exit angle, the joint between the main and outlet
arcs follows from the ``width`` of the bucket (3.1 d_j by default, thesis §6.1.2): the width is
measured across the jet, from the inlet edge to the lip for a single cup and from lip to lip for
a double cup. The section is extruded along the bucket length; a double cup is mirrored about the
splitter plane and may be closed at both ends by walls with an elliptic plan outline.

**The bucket frame** (one frame for every bucket, its solid, its particles and the runner):

* x across the width, y against the jet (the jet travels in −y), z along the bucket length;
* the jet axis is the line x = 0, z = 0: a double cup has its splitter plane at x = 0, a single
  cup has its inlet edge at x = −d_j/2, where the outer edge of the jet grazes it;
* z = 0 is the jet plane, the plane of the centreline; y = 0 is the height of the main-arc centre;
* the position angle is θ = −atan2(y − y_c, x − x_c) [deg] about the main-arc centre
  (x_c, y_c = 0), eq. 6.1.1 of the thesis, which is its x–y form: θ is 180° at the height of the
  centre on the inlet side, 90° at the bottom of the cup, and decreases towards the lip; it is
  taken in (−90°, 270°] so that it has no jump along the wetted curve.

References
----------
K. Furnes, *Flow in Pelton turbines*, MSc thesis, NTNU, 2013, ch. 6 and appendix A.
L. E. Klemetsen, *An experimental and numerical study of the free surface Pelton bucket flow*,
MSc thesis, NTNU, 2010.
Z. Zhang, *Pelton Wheels: Fundamentals and Applications*, Springer, 2016 (bucket proportions).
"""

import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from geometry.errors import DimensionError

#: Bucket width over jet diameter, B / d_j (thesis §6.1.2; Zhang 2016 gives 2.8–3.4).
WIDTH_OVER_JET = 3.1

#: Largest deviation of the facets from the arcs, as a fraction of the jet diameter.
CHORD_TOLERANCE_OVER_JET = 1e-4

#: Translation from the bucket frame of :func:`klemetsen` to the frame of the thesis case file
#: (appendix A) is ``(-main_centre[0], 0, KLEMETSEN_CASE_JET_Z)``: main-arc centre on the z axis.
KLEMETSEN_CASE_JET_Z = 0.05


class Arc(NamedTuple):
    """One of the three arcs of the section (a cylinder seen end-on).

    Attributes
    ----------
    name : str
        'inlet', 'main' or 'outlet'.
    centre : ndarray, shape (2,)
        Centre in the jet plane [m].
    radius : float
        Radius of the wetted (inner) surface [m].
    start, end : float
        Flow deflection from the jet direction at the two ends [deg].
    """

    name: str
    centre: np.ndarray
    radius: float
    start: float
    end: float

    def point(self, deflection, offset=0.0):
        """Points of the arc (or of its offset behind the wall) at given flow deflections.

        Parameters
        ----------
        deflection : array_like
            Flow deflection from the jet direction [deg].
        offset : float, optional
            Distance behind the wetted surface [m] (the wall thickness for the back face).

        Returns
        -------
        ndarray, shape (..., 2)
            Points [m].
        """
        d = np.radians(np.asarray(deflection, dtype=float))
        return self.centre - (self.radius + offset) * np.stack([np.cos(d), np.sin(d)], axis=-1)


class Centreline(NamedTuple):
    """The wetted curve of a cup in the jet plane, from the inlet edge to the lip.

    Attributes
    ----------
    points : ndarray, shape (M, 3)
        Points on the wetted surface at z = 0 [m].
    theta : ndarray, shape (M,)
        Position angle θ = −atan2(y − y_c, x − x_c) [deg] (thesis eq. 6.1.1).
    arc_length : ndarray, shape (M,)
        Distance along the curve from the inlet edge [m].
    normals : ndarray, shape (M, 3)
        Unit wall normals pointing into the fluid.
    radius : ndarray, shape (M,)
        Radius of curvature of the wall at each point [m].
    """

    points: np.ndarray
    theta: np.ndarray
    arc_length: np.ndarray
    normals: np.ndarray
    radius: np.ndarray


def position_angle(points, centre):
    """Position angle θ of points about the main-arc centre (thesis eq. 6.1.1).

    Parameters
    ----------
    points : array_like, shape (..., 2) or (..., 3)
        Points in the bucket frame [m]; only x and y are used.
    centre : array_like, shape (2,)
        Centre of the main arc (the cup bottom's circle) in the jet plane [m].

    Returns
    -------
    ndarray, shape (...)
        θ = −atan2(y − y_c, x − x_c) [deg] in (−90°, 270°].

    Examples
    --------
    >>> float(position_angle([1.0, -1.0], [1.0, 0.0])[()])
    90.0
    """
    p = np.asarray(points, dtype=float)
    theta = -np.degrees(np.arctan2(p[..., 1] - centre[1], p[..., 0] - centre[0]))
    return np.where(theta <= -90.0, theta + 360.0, theta)


def _positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise DimensionError(f"{name} = {value!r} m: must be a positive length")


def _x_displacement(radius, start, end):
    """Distance across the width covered by an arc turning from ``start`` to ``end`` [deg]."""
    return radius * (math.cos(math.radians(start)) - math.cos(math.radians(end)))


#: How closed ends close the cups (:attr:`ThreeCylinderBucket.end_shape`).
END_SHAPES = ("cylinder", "ellipsoid")


@dataclass(frozen=True)
class ThreeCylinderBucket:
    """A Pelton bucket made of three tangent cylinders; dimensions are validated on construction.

    Parameters
    ----------
    jet_diameter : float
        Jet diameter d_j [m].
    inlet_radius : float
        Radius of the inlet cylinder (splitter flank of a double cup) [m].
    main_radius : float
        Radius of the main cylinder, the bottom of the cup [m].
    outlet_radius : float
        Radius of the outlet cylinder that ends at the lip [m]; not equal to ``main_radius``.
    inlet_turn : float
        Turning of the wall along the inlet arc [deg].
    exit_angle : float
        Flow deflection at the lip, β [deg], at most 180.
    wall_thickness : float
        Thickness of the bucket wall [m].
    length : float
        Extent of the bucket along z [m].
    width : float, optional
        Width across the jet [m]: inlet edge to lip (single cup) or lip to lip (double cup);
        3.1 d_j if not given.
    inlet_angle : float, optional
        Angle between the wall and the jet at the inlet edge [deg]; half the splitter angle of a
        double cup (then it must be positive).
    splitter : bool, optional
        Double cup: the section mirrored about the splitter plane x = 0.
    closed_ends : bool, optional
        Close the cups at both ends with walls of elliptic plan outline (a real bucket); otherwise
        the section is extruded with open ends (the 2D rig of Klemetsen).
    end_shape : {"cylinder", "ellipsoid"}, optional
        How closed ends close the cups: ``"cylinder"``, an elliptic cylinder across the
        opening, keeps the section's full depth up to the end walls; ``"ellipsoid"`` intersects
        the cups with an ellipsoid whose equator is the same elliptic outline at the rim and
        whose depth holds the whole section at the bucket's middle, so that the cups grow
        shallower towards both ends and their backs rise to the rim there, as on a cast bucket
        whose back does not reach into the jet that the bucket ahead of it still receives.
    chord_tolerance : float, optional
        Largest distance between the facets and the true arcs [m]; 1e-4 d_j if not given.

    Raises
    ------
    DimensionError
        Naming the first dimension that no bucket can have.

    Examples
    --------
    >>> b = klemetsen()
    >>> round(b.width / b.jet_diameter, 3), round(b.main_radius, 3)
    (3.1, 0.06)
    >>> ThreeCylinderBucket(0.037, 0.1, 0.06, 0.025, 56.2, 142.0, 0.008, 0.1, width=0.01)
    Traceback (most recent call last):
    ...
    geometry.errors.DimensionError: width = 0.01 m cannot be reached with these radii ...
    """

    jet_diameter: float
    inlet_radius: float
    main_radius: float
    outlet_radius: float
    inlet_turn: float
    exit_angle: float
    wall_thickness: float
    length: float
    width: float | None = None
    inlet_angle: float = 0.0
    splitter: bool = False
    closed_ends: bool = False
    chord_tolerance: float | None = None
    end_shape: str = "cylinder"

    def __post_init__(self):
        _positive("jet_diameter", self.jet_diameter)
        if self.width is None:
            object.__setattr__(self, "width", WIDTH_OVER_JET * self.jet_diameter)
        if self.chord_tolerance is None:
            object.__setattr__(self, "chord_tolerance",
                               CHORD_TOLERANCE_OVER_JET * self.jet_diameter)
        for name in ("width", "inlet_radius", "main_radius", "outlet_radius", "wall_thickness",
                     "length", "chord_tolerance"):
            _positive(name, getattr(self, name))
        if not 0.0 <= self.inlet_angle < 90.0:
            raise DimensionError(f"inlet_angle = {self.inlet_angle!r} deg: must lie in [0, 90)")
        if self.splitter and self.inlet_angle <= 0.0:
            raise DimensionError("inlet_angle = 0 deg: a splitter needs a positive half-angle, "
                                 "a knife edge of zero angle has no material")
        if not self.inlet_turn > 0.0:
            raise DimensionError(f"inlet_turn = {self.inlet_turn!r} deg: must be positive")
        if not self.inlet_angle + self.inlet_turn < self.exit_angle <= 180.0:
            raise DimensionError(
                f"exit_angle = {self.exit_angle!r} deg: must exceed inlet_angle + inlet_turn "
                f"({self.inlet_angle + self.inlet_turn:g} deg) and be at most 180 deg")
        if self.outlet_radius == self.main_radius:
            raise DimensionError("outlet_radius equals main_radius: the two cylinders would be "
                                 "one, and the width could not place their joint")
        if self.chord_tolerance >= min(self.inlet_radius, self.main_radius, self.outlet_radius):
            raise DimensionError(f"chord_tolerance = {self.chord_tolerance:g} m: must be smaller "
                                 "than every radius")
        if self.end_shape not in END_SHAPES:
            raise DimensionError(f"end_shape = {self.end_shape!r}: must be one of {', '.join(END_SHAPES)}")
        if self.closed_ends and self.length <= 2.0 * self.wall_thickness:
            raise DimensionError(f"length = {self.length:g} m: closed ends need more than twice "
                                 f"the wall thickness ({2 * self.wall_thickness:g} m)")
        lo, hi = sorted(self._cup_width_range())
        if not lo < self.cup_width < hi:
            factor = 2.0 if self.splitter else 1.0
            raise DimensionError(
                f"width = {self.width:g} m cannot be reached with these radii and angles: "
                f"it must lie between {factor * lo:.4g} and {factor * hi:.4g} m")

    # -- the section -------------------------------------------------------------------------

    @property
    def cup_width(self):
        """Width of one cup, inlet edge to lip [m]."""
        return self.width / 2.0 if self.splitter else self.width

    @property
    def inlet_edge_x(self):
        """x of the inlet edge [m]: 0 at a splitter, −d_j/2 for a single cup."""
        return 0.0 if self.splitter else -self.jet_diameter / 2.0

    def _cup_width_range(self):
        """Cup widths reached with the main/outlet joint at the inlet joint and at the lip."""
        d0, d1, beta = self.inlet_angle, self.inlet_angle + self.inlet_turn, self.exit_angle
        inlet = _x_displacement(self.inlet_radius, d0, d1)
        return (inlet + _x_displacement(self.outlet_radius, d1, beta),
                inlet + _x_displacement(self.main_radius, d1, beta))

    @cached_property
    def main_outlet_joint(self):
        """Flow deflection at the joint of the main and outlet arcs [deg], set by the width."""
        d0, d1, beta = (math.radians(a) for a in (self.inlet_angle,
                                                  self.inlet_angle + self.inlet_turn,
                                                  self.exit_angle))
        rhs = (self.cup_width - self.inlet_radius * (math.cos(d0) - math.cos(d1))
               - self.main_radius * math.cos(d1) + self.outlet_radius * math.cos(beta))
        return math.degrees(math.acos(rhs / (self.outlet_radius - self.main_radius)))

    @property
    def main_turn(self):
        """Turning of the wall along the main arc [deg]."""
        return self.main_outlet_joint - self.inlet_angle - self.inlet_turn

    @property
    def outlet_turn(self):
        """Turning of the wall along the outlet arc [deg]."""
        return self.exit_angle - self.main_outlet_joint

    @cached_property
    def arcs(self):
        """The inlet, main and outlet arcs of the first cup (x ≥ inlet edge), in the jet plane."""
        turns = [self.inlet_angle, self.inlet_angle + self.inlet_turn, self.main_outlet_joint,
                 self.exit_angle]
        radii = [self.inlet_radius, self.main_radius, self.outlet_radius]
        # Each centre lies on the wall normal at the start of its arc (tangent joints).
        start = np.array([self.inlet_edge_x, 0.0])
        centres = []
        for radius, d_start, d_end in zip(radii, turns[:-1], turns[1:]):
            centre = start + radius * np.array([math.cos(math.radians(d_start)),
                                                math.sin(math.radians(d_start))])
            start = centre - radius * np.array([math.cos(math.radians(d_end)),
                                                math.sin(math.radians(d_end))])
            centres.append(centre)
        shift = np.array([0.0, centres[1][1]])
        return tuple(Arc(name, c - shift, r, a, b) for name, c, r, a, b in
                     zip(("inlet", "main", "outlet"), centres, radii, turns[:-1], turns[1:]))

    @property
    def main_centre(self):
        """Centre of the main arc in the jet plane [m] (y = 0 by the choice of frame)."""
        return self.arcs[1].centre

    def _deflections(self):
        """Flow deflection at the section's vertices and the arc of each [deg]."""
        steps, owners = [], []
        for k, arc in enumerate(self.arcs):
            radius = arc.radius + self.wall_thickness
            step = math.degrees(2.0 * math.acos(1.0 - self.chord_tolerance / radius))
            n = max(math.ceil((arc.end - arc.start) / step), 1)
            steps.append(np.linspace(arc.start, arc.end, n + 1)[(1 if k else 0):])
            owners.append(np.full(len(steps[-1]), k))
        return np.concatenate(steps), np.concatenate(owners)

    def cup_curve(self, offset=0.0):
        """Section of the first cup from the inlet edge to the lip.

        Parameters
        ----------
        offset : float, optional
            Distance behind the wetted surface [m]: 0 for the wetted curve, the wall thickness
            for the back of the wall.

        Returns
        -------
        ndarray, shape (M, 2)
            Points [m]; the fluid lies on the left when walking from the inlet edge.
        """
        deflection, owner = self._deflections()
        points = np.empty((len(deflection), 2))
        for k, arc in enumerate(self.arcs):
            points[owner == k] = arc.point(deflection[owner == k], offset)
        return points

    def profile(self):
        """The 2D wall profile of the bucket: the wetted section in the jet plane.

        Returns
        -------
        ndarray, shape (M, 2)
            Points [m] from the inlet edge to the lip (single cup), or from the mirrored lip over
            the splitter tip to the lip (double cup); the fluid lies on the left, so that
            ``boundary_particles_polyline(profile, dp, layers, fluid_side='left')`` samples it.

        Examples
        --------
        >>> p = klemetsen().profile()
        >>> round(float(p[-1, 0] - p[0, 0]) / 0.037, 3)
        3.1
        """
        curve = self.cup_curve()
        if not self.splitter:
            return curve
        mirrored = curve[::-1] * np.array([-1.0, 1.0])
        return np.vstack([mirrored[:-1], curve])

    def position_angle(self, points):
        """Position angle θ of points about the main-arc centre (thesis eq. 6.1.1).

        Parameters
        ----------
        points : array_like, shape (..., 2) or (..., 3)
            Points in the bucket frame [m]; only x and y are used.

        Returns
        -------
        ndarray, shape (...)
            θ = −atan2(y − y_c, x − x_c) [deg], taken in (−90°, 270°] so that it runs without a
            jump from above the inlet edge (over 180°) through the bottom (90°) to the lip.

        Examples
        --------
        >>> b = klemetsen()
        >>> float(b.position_angle(b.main_centre + [0.0, -0.06])[()])
        90.0
        """
        return position_angle(points, self.main_centre)

    def centreline(self):
        """The wetted curve of the first cup in the jet plane with θ, arc length and normals.

        Returns
        -------
        Centreline
            For wall-pressure and film-thickness sampling along the cup.

        Examples
        --------
        >>> c = klemetsen().centreline()
        >>> bottom = np.argmin(np.abs(c.theta - 90.0))
        >>> round(float(c.radius[bottom]), 3), c.normals[bottom].round(3).tolist()
        (0.06, [0.0, 1.0, 0.0])
        """
        deflection, owner = self._deflections()
        xy = self.cup_curve()
        radius = np.array([arc.radius for arc in self.arcs])[owner]
        d = np.radians(deflection)
        normals = np.stack([np.cos(d), np.sin(d), np.zeros_like(d)], axis=1)
        arc_length = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))]
        points = np.column_stack([xy, np.zeros(len(xy))])
        return Centreline(points, self.position_angle(xy), arc_length, normals, radius)

    @property
    def lip(self):
        """Lip of the first cup in the jet plane [m]."""
        return self.arcs[2].point(self.exit_angle)

    @property
    def inlet_edge(self):
        """Inlet edge (splitter tip) of the first cup in the jet plane [m]."""
        return self.arcs[0].point(self.inlet_angle)

    @property
    def depth(self):
        """Depth of the cup below the line from the inlet edge to the lip [m]."""
        edge, lip = self.inlet_edge, self.lip
        chord = (lip - edge) / np.linalg.norm(lip - edge)
        away = self.cup_curve() - edge
        return float(np.max(np.abs(away[:, 0] * chord[1] - away[:, 1] * chord[0])))

    # -- solids ------------------------------------------------------------------------------

    def solid(self, thickness=None):
        """Watertight solid of the bucket (manifold3d booleans) as a ``trimesh.Trimesh``; walls
        ``thickness`` [m] deep behind the same wetted surface if given
        (:func:`geometry.bucket_solid.bucket_solid`)."""
        from geometry.bucket_solid import bucket_solid

        return bucket_solid(self, thickness)

    def wetted_surface(self):
        """Open surface of the cup(s) that the water wets, normals into the fluid."""
        from geometry.bucket_solid import wetted_surface

        return wetted_surface(self)

    def write_stl(self, path):
        """Write the solid to an STL file [m] and return its path."""
        from geometry.mesh import write_mesh

        return write_mesh(self.solid(), path)

    def summary(self):
        """Named dimensions and derived quantities, SI units, for reports and ``--json``."""
        c = self.centreline()
        return {
            "jet_diameter_m": self.jet_diameter,
            "width_m": self.width,
            "length_m": self.length,
            "depth_m": self.depth,
            "wall_thickness_m": self.wall_thickness,
            "splitter": self.splitter,
            "closed_ends": self.closed_ends,
            "end_shape": self.end_shape,
            "inlet_angle_deg": self.inlet_angle,
            "exit_angle_deg": self.exit_angle,
            "arcs": [{"name": a.name, "radius_m": a.radius, "centre_m": a.centre.tolist(),
                      "turn_deg": a.end - a.start} for a in self.arcs],
            "theta_inlet_edge_deg": float(c.theta[0]),
            "theta_lip_deg": float(c.theta[-1]),
            "centreline_length_m": float(c.arc_length[-1]),
        }


def klemetsen():
    """The static bucket of Klemetsen (2010) as simulated by Furnes (2013, ch. 6), reconstructed.

    The thesis gives no three-cylinder dimensions; this reconstruction matches every number it
    does give (assumptions marked *):

    * d_j = 37 mm (table 6.1.1); width 3.1 d_j = 114.7 mm (§6.1.2), measured across the jet in the
      section plane from the inlet edge to the lip;
    * main cylinder radius 60 mm about the z axis of the case file: the circle on which the wall
      pressure was read (§6.2.1, sphere of radius 0.06 m about (0, 0, 0.05)); it carries the
      centreline from θ = 60.5° to 123.8°, the taps at 61.5°, 91° and 111° lie on it, those at
      126°, 144° and 150° on the inlet cylinder;
    * the jet axis of the case file, x = −0.05925 m (appendix A), lies 0.75 mm inside that circle,
      so the outer half of the jet needs a wider inlet: *inlet cylinder radius 100 mm, tangent to
      the wall direction at the inlet edge (inlet angle 0°) and turning it by 56.2°, which puts
      the inlet edge where the outer edge of the jet grazes it (x = −0.07775 m in the case frame)
      and the whole bucket inside the seed box of the case file (x from −0.087 to 0.053 m,
      y from −0.0705 to 0.0365 m);
    * *exit angle 142°, the outflow angle observed by Klemetsen (142.4° ± 3°, table 6.4.2),
      read as the deflection of the flow from the jet direction; *outlet cylinder radius 25 mm;
      the width then puts the main/outlet joint at θ = 60.5°;
    * *wall thickness 8 mm (the seed box leaves 10.5 mm below the cup bottom);
    * *length 0.1 m along z with open ends, centred on the jet plane: the depth of the case-file
      domain (z from −0.001 to 0.1 m) with the jet at z = 0.05 m. The thesis calls the width
      3.1 d_j; 0.115 m does not fit in the 0.101 m deep domain but does fit across the section.

    To put it in the case-file frame, translate by ``(-main_centre[0], 0, KLEMETSEN_CASE_JET_Z)``.

    Returns
    -------
    ThreeCylinderBucket

    Examples
    --------
    >>> b = klemetsen()
    >>> round(-float(b.main_centre[0]), 5)  # jet axis x in the case-file frame
    -0.05925
    """
    return ThreeCylinderBucket(
        jet_diameter=0.037, inlet_radius=0.1, main_radius=0.06, outlet_radius=0.025,
        inlet_turn=56.2, exit_angle=142.0, wall_thickness=0.008, length=0.1,
        width=WIDTH_OVER_JET * 0.037,
    )


#: Proportions of the double-cup preset, in jet diameters for the standard width 3.1 d_j; they
#: give a cup 0.92 d_j deep below the splitter tip (0.83 d_j below the tip–lip line) and a
#: length of 0.87 B, proportions of the order Zhang (2016) reports for model runners.
DOUBLE_CUP_PROPORTIONS = {
    "inlet_radius": 1.5, "main_radius": 0.6, "outlet_radius": 1.2,
    "wall_thickness": 0.1, "length": 2.7,
}


def double_cup(jet_diameter=0.037, width=None):
    """A full 3D Pelton bucket: two cups mirrored about the splitter, closed at both ends.

    The section of :class:`ThreeCylinderBucket` with a 20° splitter (inlet angle 10°), inlet turn
    30°, exit angle 165° (1 − cos β = 1.966, thesis §3.1), mirrored about x = 0 and closed by end
    walls of elliptic plan outline. The shape scales with the width.

    Parameters
    ----------
    jet_diameter : float, optional
        Jet diameter d_j [m].
    width : float, optional
        Bucket width B, lip to lip [m]; 3.1 d_j if not given.

    Returns
    -------
    ThreeCylinderBucket

    Examples
    --------
    >>> b = double_cup(0.1)
    >>> round(b.width, 3), round(b.depth / b.jet_diameter, 2), round(b.main_outlet_joint, 1)
    (0.31, 0.83, 131.4)
    """
    _positive("jet_diameter", jet_diameter)
    width = WIDTH_OVER_JET * jet_diameter if width is None else width
    _positive("width", width)
    unit = width / WIDTH_OVER_JET
    return ThreeCylinderBucket(
        jet_diameter=jet_diameter, inlet_angle=10.0, inlet_turn=30.0, exit_angle=165.0,
        width=width, splitter=True, closed_ends=True,
        **{name: ratio * unit for name, ratio in DOUBLE_CUP_PROPORTIONS.items()},
    )


#: Bucket presets by the name the command line uses.
PRESETS = {"klemetsen": klemetsen, "double-cup": double_cup}
