"""Lattice points in a band beneath a surface: the core of the boundary-particle sampler.

A surface is a *simplicial complex*: segments in 2D (a polyline), triangles in 3D (a mesh), with
its normals pointing to the fluid side. The sampler keeps every point of the cell-centred lattice
``origin + (i + 1/2) dp`` whose distance to the surface is at most ``depth`` and which lies on the
side opposite to the normals. The inside/outside test uses the pseudo-normal of the closest feature
(face, edge or vertex), which is exact for any closed or open oriented surface (Bærentzen & Aanæs
2005); a point whose closest feature is an *open* edge or end vertex lies beyond the border of an
open surface and is dropped, so that the band ends with a cut perpendicular to the surface there.

The search is vectorised. Every simplex is cut into *tiles* no longer than a few depths (pieces
of a segment; for a triangle, the cells of a grid that runs along its two long edges, so that a
long sliver becomes a row of short tiles, not a fan of slivers). Each tile enumerates, along the
dominant axis of its simplex's normal, only the lattice points of the slab within ``depth`` of
the simplex plane over the tile's bounding box grown by ``depth``; the exact closest point on the
whole simplex is computed for each candidate, and each lattice point keeps its nearest simplex.
The tiles only steer the search: distances, closest points and features come from the simplices.

References
----------
J. A. Bærentzen and H. Aanæs, "Signed distance computation using the angle weighted
pseudonormal", *IEEE Trans. Vis. Comput. Graph.* 11(3), 243–253, 2005.
"""

from typing import NamedTuple

import numpy as np

from geometry.closest import EDGE, VERTEX, closest_on_segments, closest_on_triangles
from geometry.lattice import expand_boxes, index_range

#: Candidate point–simplex pairs handled at once (small chunks stay in the processor caches).
PAIRS_PER_CHUNK = 1 << 18

#: Longest tile, in units of the band depth (a compromise between the overlap of the grown
#: bounding boxes of neighbouring tiles and their waste beside slanted simplices).
TILE_OVER_DEPTH = 4.0


class SimplexComplex(NamedTuple):
    """An oriented surface made of segments (2D) or triangles (3D).

    Attributes
    ----------
    vertices : ndarray, shape (V, d)
        Vertex positions [m].
    simplices : ndarray of int, shape (S, d)
        Vertex indices of each segment (d = 2) or triangle (d = 3).
    face_normals : ndarray, shape (S, d)
        Unit normal of each simplex, pointing into the fluid.
    vertex_normals : ndarray, shape (V, d)
        Angle-weighted pseudo-normal of each vertex (unit).
    vertex_open : ndarray of bool, shape (V,)
        True for vertices on the border of an open surface.
    simplex_edges : ndarray of int, shape (S, 3), or None
        Triangles only: the edge opposite vertex i of each triangle, as an index into the edges.
    edge_normals : ndarray, shape (E, 3), or None
        Triangles only: pseudo-normal of each edge (the normalised sum of its face normals).
    edge_open : ndarray of bool, shape (E,), or None
        Triangles only: True for border edges (edges with a single face).
    """

    vertices: np.ndarray
    simplices: np.ndarray
    face_normals: np.ndarray
    vertex_normals: np.ndarray
    vertex_open: np.ndarray
    simplex_edges: np.ndarray | None = None
    edge_normals: np.ndarray | None = None
    edge_open: np.ndarray | None = None


class BandPoints(NamedTuple):
    """Lattice points beneath a surface with the closest surface point of each.

    Attributes
    ----------
    positions : ndarray, shape (N, d)
        Lattice points [m].
    closest : ndarray, shape (N, d)
        Closest surface points [m].
    normals : ndarray, shape (N, d)
        Unit vectors from each point towards its closest surface point (into the fluid).
    """

    positions: np.ndarray
    closest: np.ndarray
    normals: np.ndarray


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0.0, n, 1.0)


#: Bits of the quantised distance packed below the lattice key for a single-sort reduction.
DISTANCE_BITS = 20


def _nearest_per_key(key, dist, depth, *arrays):
    """For each distinct key, the entries of the pair with the smallest distance.

    Keys and distances (quantised to 2^-20 of the depth) are packed into one integer, so that a
    single sort groups the keys with the nearest pair first; keys too large to pack fall back to
    a two-key sort.
    """
    if len(key) and key.max() < 2 ** (62 - DISTANCE_BITS):
        quantised = np.minimum(dist / depth, 1.0) * (2**DISTANCE_BITS - 1)
        order = np.argsort((key << DISTANCE_BITS) | quantised.astype(np.int64))
    else:
        order = np.lexsort((dist, key))
    key_sorted = key[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = key_sorted[1:] != key_sorted[:-1]
    pick = order[first]
    return (key[pick], dist[pick]) + tuple(a[pick] for a in arrays)


def _feature_normals(surface, simplex, feature):
    """Pseudo-normal and openness of the closest feature of each pair."""
    normals = surface.face_normals[simplex].copy()
    is_open = np.zeros(len(simplex), dtype=bool)
    k = surface.simplices.shape[1]
    for i in range(k):
        at_vertex = feature == VERTEX + i
        vertex = surface.simplices[simplex[at_vertex], i]
        normals[at_vertex] = surface.vertex_normals[vertex]
        is_open[at_vertex] = surface.vertex_open[vertex]
        if surface.simplex_edges is not None:
            on_edge = feature == EDGE + i
            edge = surface.simplex_edges[simplex[on_edge], i]
            normals[on_edge] = surface.edge_normals[edge]
            is_open[on_edge] = surface.edge_open[edge]
    return normals, is_open


def _segment_tiles(corners, size):
    """Bounding boxes of the pieces of each segment, at most ``size`` long."""
    length = np.linalg.norm(corners[:, 1] - corners[:, 0], axis=1)
    n = np.maximum(np.ceil(length / size).astype(np.int64), 1)
    owner = np.repeat(np.arange(len(corners)), n)
    i = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    a, step = corners[owner, 0], (corners[owner, 1] - corners[owner, 0]) / n[owner, None]
    ends = np.stack([a + i[:, None] * step, a + (i[:, None] + 1) * step], axis=1)
    return ends.min(axis=1), ends.max(axis=1), owner


def _triangle_tiles(corners, size):
    """Bounding boxes of grid cells covering each triangle, no side longer than about ``size``.

    With B the vertex opposite the shortest edge AC, the cell (i, j) is the image of
    [i/n, (i+1)/n] × [j/m, (j+1)/m] under (u, v) -> B + u ((1 - v)(A - B) + v (C - B)).
    """
    edge = np.linalg.norm(corners[:, [1, 2, 0]] - corners[:, [2, 0, 1]], axis=2)  # opposite i
    apex = np.argmin(edge, axis=1)
    rows = np.arange(len(corners))
    b = corners[rows, apex]
    a, c = corners[rows, (apex + 1) % 3], corners[rows, (apex + 2) % 3]
    along = np.maximum(np.linalg.norm(a - b, axis=1), np.linalg.norm(c - b, axis=1))
    n = np.maximum(np.ceil(along / size).astype(np.int64), 1)
    m = np.maximum(np.ceil(edge[rows, apex] / size).astype(np.int64), 1)
    owner, ij = expand_boxes(np.zeros((len(corners), 2), dtype=np.int64), np.stack([n, m], 1))
    u = ij[:, 0] / n[owner], (ij[:, 0] + 1) / n[owner]
    v = ij[:, 1] / m[owner], (ij[:, 1] + 1) / m[owner]
    ba, bc = a[owner] - b[owner], c[owner] - b[owner]
    cell = np.stack([b[owner] + uu[:, None] * ((1 - vv[:, None]) * ba + vv[:, None] * bc)
                     for uu in u for vv in v], axis=1)
    return cell.min(axis=1), cell.max(axis=1), owner


def _slab_pairs(surface, corners, group, parent, box_first, box_last, axis, dp, depth, origin,
                lo_index, extent):
    """Nearest point–simplex pairs of the slabs of the tiles in ``group`` (dominant ``axis``)."""
    dim = corners.shape[2]
    others = [b for b in range(dim) if b != axis]
    n_axis = np.abs(surface.face_normals[parent[group], axis])
    slab = np.minimum(2.0 * depth / (n_axis * dp) + 1.0,
                      box_last[group, axis] - box_first[group, axis] + 1)
    col_first = box_first[group][:, others]
    col_shape = np.maximum(box_last[group][:, others] - col_first + 1, 0)
    estimate = np.cumsum(np.prod(col_shape, axis=1) * np.maximum(slab, 0))
    bounds = np.searchsorted(estimate, np.arange(0.0, estimate[-1], PAIRS_PER_CHUNK), "right")
    bounds = np.unique(np.r_[0, bounds, len(group)])
    kept = []
    for start, stop in zip(bounds[:-1], bounds[1:]):
        local, column = expand_boxes(col_first[start:stop], col_shape[start:stop])
        tile = group[start + local]
        simplex = parent[tile]
        n, a0 = surface.face_normals[simplex], corners[simplex, 0]
        offset = origin[others] + (column + 0.5) * dp - a0[:, others]
        height = a0[:, axis] - np.einsum("ij,ij->i", n[:, others], offset) / n[:, axis]
        half = depth / np.abs(n[:, axis])
        k_first = np.maximum(np.ceil((height - half - origin[axis]) / dp - 0.5).astype(np.int64),
                             box_first[tile, axis])
        k_last = np.minimum(np.floor((height + half - origin[axis]) / dp - 0.5).astype(np.int64),
                            box_last[tile, axis])
        count = np.maximum(k_last - k_first + 1, 0)
        pick = np.repeat(np.arange(len(tile)), count)
        index = np.empty((len(pick), dim), dtype=np.int64)
        index[:, others] = column[pick]
        index[:, axis] = np.arange(len(pick)) - np.repeat(np.cumsum(count) - count, count) + \
            k_first[pick]
        owner = simplex[pick]
        points = origin + (index + 0.5) * dp
        if dim == 3:
            closest, feature = closest_on_triangles(
                points, corners[owner, 0], corners[owner, 1], corners[owner, 2]
            )
        else:
            closest, feature = closest_on_segments(points, corners[owner, 0], corners[owner, 1])
        dist = np.linalg.norm(points - closest, axis=1)
        near = dist <= depth
        key = np.ravel_multi_index(tuple((index[near] - lo_index).T), tuple(extent))
        kept.append(_nearest_per_key(key, dist[near], depth, closest[near], owner[near],
                                     feature[near]))
    return kept


def band_beneath(surface, dp, depth, origin):
    """Lattice points within ``depth`` beneath an oriented surface.

    Parameters
    ----------
    surface : SimplexComplex
        Segments (2D) or triangles (3D) with normals pointing into the fluid.
    dp : float
        Lattice spacing [m].
    depth : float
        Thickness of the band beneath the surface [m].
    origin : ndarray, shape (d,)
        Lattice origin [m]; lattice points are at ``origin + (i + 1/2) dp``.

    Returns
    -------
    BandPoints
        The lattice points on the side opposite to the normals, at a distance in (0, depth], each
        with its closest surface point and the unit vector towards it.

    Examples
    --------
    A segment along x with the fluid above: two rows of points at y = -dp/2 and -3dp/2.

    >>> import numpy as np
    >>> seg = SimplexComplex(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0, 1]]),
    ...                      np.array([[0.0, 1.0]]), np.array([[0.0, 1.0], [0.0, 1.0]]),
    ...                      np.array([True, True]))
    >>> band = band_beneath(seg, 0.25, 0.5, np.zeros(2))
    >>> sorted(set(band.positions[:, 1].tolist())), len(band.positions)
    ([-0.375, -0.125], 8)
    >>> band.normals[0].tolist()
    [0.0, 1.0]
    """
    dim = surface.vertices.shape[1]
    corners = surface.vertices[surface.simplices]  # (S, k, d)
    normals = surface.face_normals
    size = TILE_OVER_DEPTH * depth
    tile_lo, tile_hi, parent = (_triangle_tiles if dim == 3 else _segment_tiles)(corners, size)
    # Spatially coherent order, so that the per-chunk reduction removes most duplicates.
    cell = np.floor(((tile_lo + tile_hi) / 2.0 - origin) / (8.0 * dp)).astype(np.int64)
    order = np.lexsort(cell.T[::-1])
    tile_lo, tile_hi, parent = tile_lo[order], tile_hi[order], parent[order]

    # Each tile enumerates the lattice columns along the dominant normal axis of its simplex
    # over its bounding box grown by depth, and in each column only the points of the slab
    # |distance to the simplex plane| <= depth. Tiles are grouped by that axis.
    box_first, box_last = index_range(tile_lo - depth, tile_hi + depth, dp, origin)
    lo_index = box_first.min(axis=0)
    extent = box_last.max(axis=0) - lo_index + 1
    dominant = np.argmax(np.abs(normals[parent]), axis=1)
    kept = []
    for axis in range(dim):
        group = np.flatnonzero(dominant == axis)
        if len(group):
            kept += _slab_pairs(surface, corners, group, parent, box_first, box_last, axis,
                                dp, depth, origin, lo_index, extent)
    if not kept:
        empty = np.empty((0, dim))
        return BandPoints(empty, empty, empty)
    merged = [np.concatenate(column) for column in zip(*kept)]
    key, dist, closest, simplex, feature = _nearest_per_key(merged[0], merged[1], depth,
                                                            *merged[2:])
    index = np.stack(np.unravel_index(key, tuple(extent)), axis=1) + lo_index
    points = origin + (index + 0.5) * dp

    pseudo, is_open = _feature_normals(surface, simplex, feature)
    beneath = (np.einsum("ij,ij->i", points - closest, pseudo) < 0.0) & ~is_open & (dist > 0.0)
    points, closest = points[beneath], closest[beneath]
    return BandPoints(points, closest, _unit(closest - points))


def _angle_weighted_vertex_normals(vertices, simplices, face_normals):
    """Unit pseudo-normal of every vertex: the face normals weighted by the face's angle at the
    vertex (Bærentzen & Aanæs 2005), the normal that makes the closest-vertex sign test exact."""
    corners = vertices[simplices]
    weights = np.empty(simplices.shape)
    for i in range(3):
        u = _unit(corners[:, (i + 1) % 3] - corners[:, i])
        v = _unit(corners[:, (i + 2) % 3] - corners[:, i])
        weights[:, i] = np.arccos(np.clip(np.einsum("ij,ij->i", u, v), -1.0, 1.0))
    normals = np.zeros_like(vertices)
    for i in range(3):
        np.add.at(normals, simplices[:, i], weights[:, i, None] * face_normals)
    return _unit(normals)


def triangle_complex(vertices, faces):
    """The :class:`SimplexComplex` of a triangle mesh (normals from the winding, right-handed).

    Parameters
    ----------
    vertices : ndarray, shape (V, 3)
        Vertex positions [m]; shared vertices must be merged.
    faces : ndarray of int, shape (F, 3)
        Triangles, counter-clockwise seen from the fluid side.

    Returns
    -------
    SimplexComplex
        With face, edge and vertex pseudo-normals and the open (border) edges and vertices.

    Examples
    --------
    >>> import numpy as np
    >>> sc = triangle_complex(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    >>> sc.face_normals.tolist(), bool(sc.edge_open.all()), bool(sc.vertex_open.all())
    ([[0.0, 0.0, 1.0]], True, True)
    """
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces, dtype=np.int64)
    corners = vertices[faces]
    face_normals = _unit(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))
    # Edge opposite vertex i of each face, as a sorted vertex pair.
    pairs = np.stack([faces[:, [1, 2]], faces[:, [2, 0]], faces[:, [0, 1]]], axis=1)
    pairs = np.sort(pairs.reshape(-1, 2), axis=1)
    _, first, inverse, faces_per_edge = np.unique(
        pairs[:, 0] * len(vertices) + pairs[:, 1], return_index=True, return_inverse=True,
        return_counts=True)
    unique = pairs[first]
    edge_normals = np.zeros((len(unique), 3))
    np.add.at(edge_normals, inverse, np.repeat(face_normals, 3, axis=0))
    edge_open = faces_per_edge == 1
    vertex_open = np.zeros(len(vertices), dtype=bool)
    vertex_open[unique[edge_open].ravel()] = True
    return SimplexComplex(
        vertices, faces, face_normals,
        _angle_weighted_vertex_normals(vertices, faces, face_normals), vertex_open,
        inverse.reshape(-1, 3), _unit(edge_normals), edge_open,
    )


def segment_complex(points, closed, fluid_side):
    """The :class:`SimplexComplex` of a polyline in the plane.

    Parameters
    ----------
    points : ndarray, shape (M, 2)
        Polyline vertices [m], consecutive duplicates removed.
    closed : bool
        Join the last point to the first.
    fluid_side : {'left', 'right'}
        Side of the fluid when walking from the first point to the last.

    Returns
    -------
    SimplexComplex
        Segments with unit normals into the fluid, vertex pseudo-normals (the normalised sum of
        the two adjacent segment normals) and open end vertices for an open polyline.

    Examples
    --------
    >>> import numpy as np
    >>> sc = segment_complex(np.array([[0.0, 0.0], [1.0, 0.0]]), False, "left")
    >>> sc.face_normals.tolist(), sc.vertex_open.tolist()
    ([[0.0, 1.0]], [True, True])
    """
    m = len(points)
    simplices = np.stack([np.arange(m), np.roll(np.arange(m), -1)], axis=1)
    if not closed:
        simplices = simplices[:-1]
    tangent = _unit(points[simplices[:, 1]] - points[simplices[:, 0]])
    left = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    face_normals = left if fluid_side == "left" else -left
    vertex_normals = np.zeros_like(points)
    for i in range(2):
        np.add.at(vertex_normals, simplices[:, i], face_normals)
    vertex_open = np.zeros(m, dtype=bool)
    if not closed:
        vertex_open[[0, -1]] = True
    return SimplexComplex(points, simplices, face_normals, _unit(vertex_normals), vertex_open)

