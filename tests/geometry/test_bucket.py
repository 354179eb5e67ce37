"""Three-cylinder buckets: the Klemetsen reconstruction, the double cup, formulas, validation."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from geometry.bucket import (KLEMETSEN_CASE_JET_Z, ThreeCylinderBucket, double_cup, klemetsen)
from geometry.errors import DimensionError
from geometry.mesh import load_mesh

#: Pressure-tap angles of Klemetsen (thesis appendix B.5) [deg].
TAPS_DEG = [61.5, 91.0, 111.0, 126.0, 144.0, 150.0]


def circumradius(a, b, c):
    """Radius of the circle through three points in the plane [m]."""
    ab, bc, ca = np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c)
    area2 = abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return ab * bc * ca / (2.0 * area2)


def test_klemetsen_width_is_3_1_jet_diameters():
    b = klemetsen()
    profile = b.profile()
    assert b.width == pytest.approx(3.1 * 0.037)
    assert profile[-1, 0] - profile[0, 0] == pytest.approx(3.1 * 0.037, rel=1e-9)
    lip_inner_x = b.solid().vertices[:, 0].max()
    assert lip_inner_x > profile[-1, 0]  # the lip's back face lies beyond the wetted lip


def test_klemetsen_curvature_radius_is_the_pressure_circle_at_the_taps():
    b = klemetsen()
    c = b.centreline()
    xy = c.points[:, :2]
    for theta in TAPS_DEG[:3]:
        i = int(np.argmin(np.abs(c.theta - theta)))
        assert np.linalg.norm(xy[i] - b.main_centre) == pytest.approx(0.06, rel=1e-9)
        assert circumradius(xy[i - 1], xy[i], xy[i + 1]) == pytest.approx(0.06, rel=1e-6)
        assert c.radius[i] == pytest.approx(0.06)


def test_klemetsen_matches_the_case_file_frame():
    b = klemetsen()
    offset = np.array([-b.main_centre[0], 0.0, KLEMETSEN_CASE_JET_Z])
    assert offset[0] == pytest.approx(-0.05925, abs=1e-5)  # jet axis x of appendix A
    lo, hi = b.solid().bounds + offset
    assert lo[0] > -0.087 and hi[0] < 0.053  # seed box of the case file
    assert lo[1] > -0.0705 and hi[1] < 0.0365
    assert lo[2] == pytest.approx(0.0) and hi[2] == pytest.approx(0.1)
    c = b.centreline()
    assert c.theta.min() < min(TAPS_DEG) and c.theta.max() > max(TAPS_DEG)


def test_centreline_theta_runs_from_inlet_through_bottom_to_lip():
    b = klemetsen()
    c = b.centreline()
    assert (np.diff(c.theta) < 0).all()
    bottom = int(np.argmin(c.points[:, 1]))
    assert c.theta[bottom] == pytest.approx(90.0, abs=1.0)
    assert c.arc_length[-1] == pytest.approx(
        sum(a.radius * math.radians(a.end - a.start) for a in b.arcs), rel=1e-4)
    # the last facet before the lip has turned the jet (travelling in -y) by the exit angle,
    # less half a facet of the chord tolerance
    tangent = c.points[-1, :2] - c.points[-2, :2]
    turn = math.degrees(math.acos(np.dot(tangent / np.linalg.norm(tangent), [0.0, -1.0])))
    assert 141.0 < turn < 142.0


def test_klemetsen_solid_volume_and_wetted_area_against_formulas():
    b = klemetsen()
    t = b.wall_thickness
    sector_area = sum(math.radians(a.end - a.start) * ((a.radius + t) ** 2 - a.radius**2) / 2
                      for a in b.arcs)
    solid = b.solid()
    assert solid.is_watertight
    assert solid.volume == pytest.approx(sector_area * b.length, rel=1e-4)
    arc_length = sum(a.radius * math.radians(a.end - a.start) for a in b.arcs)
    assert b.wetted_surface().area == pytest.approx(arc_length * b.length, rel=1e-4)


def test_profile_normals_point_into_the_cup():
    b = klemetsen()
    p = b.profile()
    tangent = np.diff(p, axis=0)
    left = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    mid = (p[1:] + p[:-1]) / 2
    main = (b.position_angle(mid) > 65) & (b.position_angle(mid) < 120)
    assert (np.einsum("ij,ij->i", left[main], b.main_centre - mid[main]) > 0).all()


@pytest.mark.parametrize("bucket", [klemetsen(), double_cup(0.037), double_cup(0.1, 0.34),
                                    dataclasses.replace(klemetsen(), closed_ends=True)],
                         ids=["klemetsen", "double-cup", "double-cup-wide", "klemetsen-closed"])
def test_presets_are_watertight_single_bodies(bucket):
    solid = bucket.solid()
    assert solid.is_watertight and solid.is_winding_consistent
    assert solid.body_count == 1 and solid.volume > 0
    assert bucket.wetted_surface().is_winding_consistent


def test_double_cup_is_mirror_symmetric_with_lips_at_half_width():
    b = double_cup(0.1)
    solid = b.solid()
    mirrored = solid.vertices * [-1.0, 1.0, 1.0]
    assert cKDTree(solid.vertices).query(mirrored)[0].max() < 1e-9
    profile = b.profile()
    assert profile[[0, -1], 0] == pytest.approx([-b.width / 2, b.width / 2])
    assert solid.extents[2] == pytest.approx(b.length)
    wetted = b.wetted_surface()
    top = wetted.triangles_center[:, 1] > b.inlet_edge[1] - 1e-3
    assert not top.any()  # the opening is not part of the wetted surface
    bottom = int(np.argmin(wetted.triangles_center[:, 1]))
    assert wetted.face_normals[bottom][1] > 0.9  # into the cup


def test_stl_round_trip_in_millimetres(tmp_path):
    b = double_cup(0.05)
    solid = b.solid()
    path = b.write_stl(tmp_path / "bucket.stl")
    back = load_mesh(path)
    assert back.is_watertight
    assert back.volume == pytest.approx(solid.volume, rel=1e-5)
    scaled = solid.copy()
    scaled.apply_scale(1000.0)
    scaled.export(tmp_path / "bucket_mm.stl")
    assert load_mesh(tmp_path / "bucket_mm.stl", units="mm").volume == pytest.approx(
        solid.volume, rel=1e-5)


@pytest.mark.parametrize("change, word", [
    ({"wall_thickness": -0.01}, "wall_thickness"),
    ({"width": 0.01}, "width"),
    ({"width": 1.0}, "width"),
    ({"exit_angle": 190.0}, "exit_angle"),
    ({"exit_angle": 50.0}, "exit_angle"),
    ({"outlet_radius": 0.06}, "outlet_radius"),
    ({"jet_diameter": 0.0}, "jet_diameter"),
    ({"inlet_angle": 95.0}, "inlet_angle"),
    ({"splitter": True}, "inlet_angle"),
    ({"closed_ends": True, "length": 0.01}, "length"),
    ({"main_radius": float("nan")}, "main_radius"),
])
def test_nonsense_dimensions_are_named(change, word):
    with pytest.raises(DimensionError, match=word):
        dataclasses.replace(klemetsen(), **change)


def test_width_defaults_to_3_1_jet_diameters():
    b = ThreeCylinderBucket(0.04, 0.1, 0.06, 0.025, 56.2, 142.0, 0.008, 0.1)
    assert b.width == pytest.approx(0.124)
    assert double_cup(0.2).width == pytest.approx(0.62)


@pytest.mark.parametrize("bucket", [double_cup(0.037), dataclasses.replace(klemetsen(), closed_ends=True)], ids=["double-cup", "klemetsen-closed"])
def test_thicker_walls_grow_outwards_and_leave_the_cups_alone(bucket):
    """The walls of a coarse particle spacing (3 dp of 6.2 mm behind 3.7 mm of design wall) are
    added behind the wetted surface, the end walls included: the wetted surface stays on the
    solid's boundary and the outer length grows by twice the extra thickness."""
    import trimesh

    t, thick = bucket.wall_thickness, 3 * 0.037 / 6
    solid = bucket.solid(thick)
    assert solid.is_watertight and solid.body_count == 1
    assert solid.extents[2] == pytest.approx(bucket.length + 2 * (thick - t), rel=1e-6)
    points = bucket.wetted_surface().triangles_center
    _, distance, _ = trimesh.proximity.closest_point(solid, points)
    # the facets of the arcs and ellipses meet within the chord tolerance
    assert distance.max() < 2 * bucket.chord_tolerance
    # the wall behind the cups' ends is the full thickness deep
    ends = np.abs(points[:, 2]) > 0.95 * (0.5 * bucket.length - t)
    assert ends.any()
    inside = trimesh.proximity.signed_distance(solid, points[ends] - 0.9 * thick * bucket.wetted_surface().face_normals[ends])
    assert np.all(inside > 0.0)


def test_ellipsoidal_ends_keep_the_middle_section_and_make_the_cups_shallower_towards_the_ends():
    """end_shape = "ellipsoid": the wetted section at the bucket's middle is the three-cylinder
    section (within the facets' chord tolerance), and the cups' bottom rises towards the ends,
    reaching the rim's height at the elliptic outline."""
    b = dataclasses.replace(double_cup(0.037), end_shape="ellipsoid")
    solid, wetted = b.solid(), b.wetted_surface()
    assert solid.is_watertight and solid.body_count == 1
    rim = b.profile()[:, 1].max()
    inner_end = b.length / 2 - b.wall_thickness

    def lowest(z, surface=wetted):
        """The cups' lowest point in the section z = const [m]."""
        return surface.section(plane_origin=[0.0, 0.0, z], plane_normal=[0.0, 0.0, 1.0]).vertices[:, 1].min()

    middle_depth = lowest(0.0, double_cup(0.037).wetted_surface())
    assert lowest(0.0) == pytest.approx(middle_depth, abs=0.02 * (rim - middle_depth))
    depths = [rim - lowest(f * inner_end) for f in (0.0, 0.6, 0.8, 0.95)]
    assert all(a > b for a, b in zip(depths[1:], depths[2:])) and depths[-1] < 0.4 * depths[0]
    thick = b.solid(3 * 0.037 / 6)
    assert thick.is_watertight and thick.extents[2] == pytest.approx(b.length + 2 * (3 * 0.037 / 6 - b.wall_thickness), rel=1e-6)


def test_an_unknown_end_shape_is_named():
    with pytest.raises(DimensionError, match="end_shape"):
        dataclasses.replace(double_cup(0.037), end_shape="sphere")
