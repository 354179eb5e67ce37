"""The loop over a particle's neighbours, written once for every pair kernel.

A pair kernel sums, for a particle i, a quantity over the particles j within the kernel support
2h of it (and, with a plane of symmetry, over their mirror images j', :mod:`sph.mirror`). The
particles are sorted by cell (:mod:`sph.neighbours`), so the candidates j of one row of cells
along x are one contiguous index range: the loop runs over the regions searched (fluid, then
boundary particles), the rows of cells around i's cell (:func:`neighbour_row`), the particles
of each row and their images, in that order, and hands every pair within the support to the
kernel's per-pair function. That order is the summation order, the same in every kernel and on
every device.

:func:`make_neighbour_loop` builds the loop around a per-pair ``wp.func``; the kernel that calls
it keeps what is particular to it (which particles take part, their own terms, what is written).
The per-pair function receives and returns the kernel's accumulator (a ``wp.struct`` of its
sums) and reads the neighbour's data through a second struct (its arrays and the values of
particle i), so the loop reads no more per neighbour than the position it tests.

The positions the loop tests are a float32 copy of the float64 positions the integrator keeps
(made once before each group of loops, :meth:`sph.Solver._loop_positions`). Most candidates of
a row of cells lie outside the support, so the loop is dominated by reading and testing their
positions: float32 halves the bytes read per candidate and the arithmetic is single precision.
The separation of two float32 positions is exact once rounded (Sterbenz), so its error is the
rounding of the positions themselves, 6e-8 |x|: below 1e-4 dp for a domain within 1.5 m of the
origin at dp = 1 mm, and r_ji = -r_ij still holds exactly, so the pair terms stay antisymmetric.
"""

from __future__ import annotations

import functools
from typing import Any

import warp as wp

from sph.scheme import Scheme

wp.set_module_options({"enable_backward": False})

FLUID_REGION = wp.constant(0)
"""Region index of the fluid particles (and inlet buffers): sort keys from n_cells."""
BOUNDARY_REGION = wp.constant(1)
"""Region index of the boundary particles: sort keys from 0."""


@wp.func_native("return a.data[j];")
def contiguous_vec3(a: wp.array(dtype=wp.vec3), j: int) -> wp.vec3:
    """Element j of a contiguous array (every array of a :class:`sph.Solver`), read without
    the stride and negative-index arithmetic of ``a[j]``: in the neighbour loops that
    arithmetic is a third of the instructions spent on a candidate."""
    ...


@wp.func_native("return a.data[j];")
def contiguous_float(a: wp.array(dtype=float), j: int) -> float:
    """Element j of a contiguous float array, as :func:`contiguous_vec3`."""
    ...


@wp.func
def row_cells(cell: int, row: int, reach: int, nx: int, ny: int, nz: int):
    """(ix, y, z): the x index of ``cell`` and the y and z indices of row ``row`` of the cells
    within ``reach`` cells of it (rows over (dy, dz) in [-reach, reach]^2, dz = 0 in 2D);
    y = -1 for a row outside the grid."""
    width = 2 * reach + 1
    ix = cell % nx
    y = (cell // nx) % ny + row % width - reach
    z = cell // (nx * ny)
    if nz > 1:
        z = z + row // width - reach
    if y < 0 or y >= ny or z < 0 or z >= nz:
        y = -1
    return ix, y, z


@wp.func
def neighbour_row(cell: int, row: int, reach: int, region: int, nx: int, ny: int, nz: int, cell_start: wp.array(dtype=int)):
    """Index range [start, end) of the sorted particles of one region (key offset ``region``:
    0 for boundary particles, n_cells for fluid) in row ``row`` of the cells within ``reach``
    cells of ``cell``: rows run over (dy, dz) in [-reach, reach]^2 (2D: dz = 0); each row spans
    the cells ix - reach ... ix + reach, contiguous in memory because the particles are sorted
    by key."""
    ix, y, z = row_cells(cell, row, reach, nx, ny, nz)
    if y < 0:
        return int(0), int(0)
    base = region + nx * (y + ny * z)
    c0 = base + wp.max(ix - reach, 0)
    c1 = base + wp.min(ix + reach, nx - 1)
    return cell_start[c0], cell_start[c1 + 1]


TRIM_PAD = 0.01
"""Margin [cells] added to the support when a row of cells is trimmed to it
(:func:`trimmed_neighbour_row`): the row's ends are found from float32 positions, whose rounding
(below 1e-3 cells for grids of fewer than 10^4 cells a side) must not drop a cell that holds
a neighbour the float64 sort put there."""


@wp.func
def slab_gap(u: float, c: int, n: int):
    """Distance [cells] from the coordinate u [cells] to the slab of cells [c, c + 1) of a grid
    of n cells along that axis, with the grid's first and last slabs open outward (a particle or
    point beyond the grid is kept in its edge cell, :func:`sph.neighbours.assign_cells`)."""
    g = float(0.0)
    if c > 0 and u < float(c):
        g = float(c) - u
    if c < n - 1 and u > float(c + 1):
        g = u - float(c + 1)
    return g


@wp.func
def trimmed_neighbour_row(cell: int, row: int, reach: int, region: int, nx: int, ny: int, nz: int, cell_start: wp.array(dtype=int), u: wp.vec3, radius: float):
    """The index range of :func:`neighbour_row` trimmed to a sphere (``Physics.trim_rows``).

    The row is trimmed to the sphere of ``radius`` [cells] about the point u (its position in
    cells from the grid's corner): a row whose cells all lie farther from u is empty, and of the
    others only the cells that reach within ``radius`` of u along x are kept. With the support
    (plus :data:`TRIM_PAD`) as radius no neighbour within the support is dropped, and the pairs
    visited, and their order, are those of the whole row: only candidates the support test
    would reject are skipped (in 3D with cells of edge h about a third of them)."""
    ix, y, z = row_cells(cell, row, reach, nx, ny, nz)
    if y < 0:
        return int(0), int(0)
    gz = float(0.0)
    if nz > 1:
        gz = slab_gap(u[2], z, nz)
    gy = slab_gap(u[1], y, ny)
    g2 = gy * gy + gz * gz
    r2 = radius * radius
    if g2 >= r2:
        return int(0), int(0)
    half = wp.sqrt(r2 - g2)
    c0 = wp.max(wp.max(ix - reach, 0), wp.min(int(wp.floor(u[0] - half)), nx - 1))
    c1 = wp.min(wp.min(ix + reach, nx - 1), wp.max(int(wp.floor(u[0] + half)), 0))
    if c1 < c0:
        return int(0), int(0)
    base = region + nx * (y + ny * z)
    return cell_start[base + c0], cell_start[base + c1 + 1]


MASK_BITS = 64
"""Candidates tested per pass of a row with ``Physics.row_masks``: the bits of its two masks."""


def n_rows(dim: int, reach: int) -> int:
    """Rows of cells a particle searches: 2 reach + 1 in 2D, (2 reach + 1)^2 in 3D."""
    return (2 * reach + 1) ** (dim - 1)


@functools.lru_cache(maxsize=None)
def _make_loops(s: Scheme, pair, mirror: bool, own_region: bool):
    """(particle loop, cell loop) of :func:`make_neighbour_loop`; the particle loop finds its
    cell from the sort keys and calls the cell loop."""
    rows = n_rows(s.dim, s.cells_per_support)
    reach = s.cells_per_support
    support2 = s.support**2
    mirror_images, near, separation, _, _ = s.mirror
    images = mirror_images if mirror else 1
    trim = s.trim_rows
    masks = s.row_masks

    @wp.func
    def same_particle(i: int, j: int):
        if wp.static(own_region):
            return i == j
        return False

    @wp.func
    def visit(acc: Any, ctx: Any, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        """The pair within the support, or the accumulator unchanged. An early return, not a
        conditional assignment in the loop: that would select between two copies of the
        accumulator at every candidate, which the CPU build does not optimise away for a struct."""
        if r2 >= support2:
            return acc
        return pair(acc, ctx, j, image, region, r_ij, r2)

    @wp.func
    def candidate_separation(i: int, xi: wp.vec3, near_plane: bool, c: int, pos: wp.array(dtype=wp.vec3)):
        """r_ij of candidate c = j images + image (the self-pair's image 0 included: the
        caller excludes it)."""
        j = c // wp.static(images)
        if wp.static(images == 1):
            return xi - contiguous_vec3(pos, j)
        return separation(xi, contiguous_vec3(pos, j), c - j * wp.static(images), False, near_plane)

    @wp.func
    def mark_within(i: int, xi: wp.vec3, near_plane: bool, first: int, stop: int, pos: wp.array(dtype=wp.vec3)):
        """Mask of the candidates c of [first, min(stop, first + 32)) within the support, bit c
        - first; i's own image 0 unmarked."""
        within = wp.uint32(0)
        bit = wp.uint32(1)
        for c in range(first, wp.min(stop, first + 32)):
            r_ij = candidate_separation(i, xi, near_plane, c, pos)
            if wp.dot(r_ij, r_ij) < wp.static(support2):
                within = within | bit
            bit = bit << wp.uint32(1)
        if wp.static(own_region):
            own = i * wp.static(images) - first
            if own >= 0 and own < 32:
                within = within & ~(wp.uint32(1) << wp.uint32(own))
        return within

    @wp.func
    def masked_row(i: int, xi: wp.vec3, near_plane: bool, start: int, end: int, region: int, acc: Any, ctx: Any, pos: wp.array(dtype=wp.vec3)):
        """The pairs of one row of candidates [start, end) in two passes (``Physics.row_masks``):
        candidates c = j images + image, MASK_BITS at a time, are tested and those within the
        support marked in two 32-bit masks (i's own image 0 unmarked); then the marked ones are
        visited, lowest bit first, so the pairs and their order are those of the one-pass loop.
        Two words of 32 bits: a row of cells of edge h holds about 40 candidates, so one word
        would split most rows into two passes (the pair terms then ran 400 times a particle
        instead of 368, scripts/pair_loop_sass.py), and one 64-bit word would make the test of
        every candidate shift and mask in 64 bits."""
        first = start * wp.static(images)
        stop = end * wp.static(images)
        for chunk in range(first, stop, wp.static(MASK_BITS)):
            low = mark_within(i, xi, near_plane, chunk, stop, pos)
            high = mark_within(i, xi, near_plane, chunk + 32, stop, pos)
            while low != wp.uint32(0) or high != wp.uint32(0):
                c = chunk
                word = low
                if low == wp.uint32(0):
                    c = chunk + 32
                    word = high
                rest = word & (word - wp.uint32(1))
                c = c + wp.bit_count((word ^ rest) - wp.uint32(1))  # the lowest marked bit
                if low == wp.uint32(0):
                    high = rest
                else:
                    low = rest
                j = c // wp.static(images)
                r_ij = candidate_separation(i, xi, near_plane, c, pos)
                acc = pair(acc, ctx, j, c - j * wp.static(images), region, r_ij, wp.dot(r_ij, r_ij))
        return acc

    @wp.func
    def cell_loop(
        i: int,
        xi: wp.vec3,
        cell: int,
        first_region: int,
        end_region: int,
        acc: Any,
        ctx: Any,
        pos: wp.array(dtype=wp.vec3),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        lo: wp.vec3,
        inv_cell: float,
    ):
        near_plane = near(xi)
        n_cells = nx * ny * nz
        u = wp.vec3(0.0)
        radius = float(0.0)
        if wp.static(trim):
            u = (xi - lo) * inv_cell
            radius = wp.static(s.support) * inv_cell + TRIM_PAD
        for region in range(first_region, end_region):
            for row in range(rows):
                start = int(0)
                end = int(0)
                if wp.static(trim):
                    start, end = trimmed_neighbour_row(cell, row, reach, n_cells * (1 - region), nx, ny, nz, cell_start, u, radius)
                else:
                    start, end = neighbour_row(cell, row, reach, n_cells * (1 - region), nx, ny, nz, cell_start)
                if wp.static(masks):
                    acc = masked_row(i, xi, near_plane, start, end, region, acc, ctx, pos)
                else:
                    for j in range(start, end):
                        for image in range(wp.static(images)):
                            r_ij = separation(xi, contiguous_vec3(pos, j), image, same_particle(i, j), near_plane)
                            acc = visit(acc, ctx, j, image, region, r_ij, wp.dot(r_ij, r_ij))
        return acc

    @wp.func
    def neighbour_loop(
        i: int,
        xi: wp.vec3,
        first_region: int,
        end_region: int,
        acc: Any,
        ctx: Any,
        pos: wp.array(dtype=wp.vec3),
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        lo: wp.vec3,
        inv_cell: float,
    ):
        cell = keys[i] % (nx * ny * nz)
        return cell_loop(i, xi, cell, first_region, end_region, acc, ctx, pos, cell_start, nx, ny, nz, lo, inv_cell)

    return neighbour_loop, cell_loop


def make_neighbour_loop(s: Scheme, pair, mirror: bool = True, own_region: bool = True):
    """The neighbour loop of scheme ``s`` around the per-pair function ``pair``.

    Parameters
    ----------
    s : Scheme
        Kernel support, cells per support, dimension and symmetry plane.
    pair : wp.func
        ``pair(acc, ctx, j, image, region, r_ij, r2) -> acc``: the accumulator after pair
        (i, j) — j the sorted index of the neighbour, ``image`` 0 for j itself and 1 for its
        mirror image, ``region`` :data:`FLUID_REGION` or :data:`BOUNDARY_REGION`, r_ij = x_i -
        x_j [m] (x_j' for the image) and r2 = |r_ij|^2 < (2h)^2 [m^2].
    mirror : bool
        Visit the mirror images of the scheme's symmetry plane (False: the neighbours only).
    own_region : bool
        Particle i lies in one of the regions searched, so the pair of i with itself is skipped.
        False (a wall particle searching the fluid, a fluid particle searching the walls: i is
        never a candidate) drops the test from the innermost loop, where it would keep the CPU
        build from simplifying a loop whose candidates are mostly out of reach.

    Returns
    -------
    wp.func
        ``loop(i, xi, first_region, end_region, acc, ctx, pos, keys, cell_start, nx, ny, nz, lo,
        inv_cell) -> acc``: ``acc`` after every pair of particle i (at x_i [m], float32 like ``pos``) with the neighbours of the
        regions ``first_region`` <= region < ``end_region`` (i itself excluded).
    """
    return _make_loops(s, pair, mirror, own_region)[0]


def make_point_loop(s: Scheme, pair, mirror: bool = True):
    """The same loop around a point that is no particle (a probe, a buffer site of another
    particle set): its cell is given, not read from the sort keys.

    Returns
    -------
    wp.func
        ``loop(-1, x, cell, first_region, end_region, acc, ctx, pos, cell_start, nx, ny, nz, lo,
        inv_cell) -> acc``: ``acc`` after every pair of the point x [m] (float32) in cell ``cell``
        (:func:`point_cell`) with the particles of the regions searched; ``r_ij`` is x - x_j.
    """
    return _make_loops(s, pair, mirror, False)[1]


@wp.func
def point_cell(x: wp.vec3, lo: wp.vec3, inv_cell: float, nx: int, ny: int, nz: int):
    """Linear index of the grid cell holding x [m] (x fastest), clamped onto the grid: a point
    outside it searches the cells of the nearest edge, whose particles the support test then
    rejects if they are out of reach."""
    ix = wp.clamp(int(wp.floor((x[0] - lo[0]) * inv_cell)), 0, nx - 1)
    iy = wp.clamp(int(wp.floor((x[1] - lo[1]) * inv_cell)), 0, ny - 1)
    iz = wp.clamp(int(wp.floor((x[2] - lo[2]) * inv_cell)), 0, nz - 1)
    return ix + nx * (iy + ny * iz)


@wp.kernel
def narrow_positions(pos: wp.array(dtype=wp.vec3d), pos_loop: wp.array(dtype=wp.vec3)):
    """The float32 positions of the neighbour loops [m] from the integrator's float64 ones."""
    i = wp.tid()
    pos_loop[i] = wp.vec3(pos[i])
