"""Cell-linked neighbour search with the particle arrays kept sorted by cell.

The domain box is divided into cubic cells of edge 2h or h (the kernel support 2h over
``cells_per_support``). Every step the
particles are given a key, the linear index of their cell (x fastest) plus ``n_cells`` for fluid
particles, sorted by it with a radix sort, and all per-particle arrays are gathered into that
order. So the boundary particles come first and the fluid after them, each sorted by cell, and
the particles of one cell and of a whole row of three cells along x sit contiguously in memory
(as DualSPHysics does, Dominguez et al. 2011, Comput. Phys. Commun. 182, 1651): a wall particle
searches the fluid region only, and kernels can be launched over one region. ``cell_start[k]``
is the first sorted index whose key is >= k, so a row of cells [c0, c1] of a region starting at
key offset ``r`` is the index range ``cell_start[r + c0] : cell_start[r + c1 + 1]``. Particles
outside the box are marked removed, counted and sorted behind all live particles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import warp as wp

from sph.kinds import BUFFER, FLUID, INLET_FIRST, REMOVED  # noqa: F401 (FLUID: the codes read with the cells)

wp.set_module_options({"enable_backward": False})

#: health codes raised here (see sph.health): a position is NaN/Inf; a body particle left the box
CODE_NONFINITE = wp.constant(1)
CODE_BODY_LEFT = wp.constant(4)


@dataclass(frozen=True)
class CellGrid:
    """A box of cells of edge ``cell`` [m] starting at ``lo`` [m], with ``dims`` cells per axis."""

    lo: tuple
    cell: float
    dims: tuple

    @classmethod
    def covering(cls, lo, hi, cell: float, dim: int) -> "CellGrid":
        """The grid of cells of edge ``cell`` that covers the box [lo, hi] (one layer in z for 2D)."""
        lo = np.asarray(lo, float)
        hi = np.asarray(hi, float)
        dims = np.maximum(np.ceil((hi - lo) / cell).astype(int), 1)
        if dim == 2:  # one layer of cells centred on the plane z = 0
            dims[2] = 1
            lo[2] = -0.5 * cell
        if int(np.prod(dims)) > 2**31 - 2:
            raise ValueError(f"the domain needs {int(np.prod(dims))} cells of {cell} m: too many; shrink the domain")
        return cls(tuple(float(v) for v in lo), float(cell), tuple(int(v) for v in dims))

    @property
    def n_cells(self) -> int:
        return self.dims[0] * self.dims[1] * self.dims[2]


@wp.kernel
def assign_cells(
    pos: wp.array(dtype=wp.vec3d),
    kind: wp.array(dtype=int),
    lo: wp.vec3d,
    inv_cell: wp.float64,
    nx: int,
    ny: int,
    nz: int,
    keys: wp.array(dtype=int),
    order: wp.array(dtype=int),
    removed: wp.array(dtype=int),
    health_count: wp.array(dtype=int),
    health_first: wp.array(dtype=int),
):
    """Sort key of each particle; fluid particles leaving the box become REMOVED and are counted,
    a boundary or inlet particle leaving it raises CODE_BODY_LEFT (they must stay in the domain).
    A resolution level's buffer site that its moving zone carried past the box is kept in the
    nearest edge cell: the neighbour loops measure distances from the true positions, so it
    meets the particles within its support there and no others."""
    i = wp.tid()
    order[i] = i
    n_cells = nx * ny * nz
    sentinel = 2 * n_cells
    k = kind[i]
    if k == REMOVED:
        keys[i] = sentinel
        return
    p = pos[i]
    if not (wp.isfinite(p[0]) and wp.isfinite(p[1]) and wp.isfinite(p[2])):
        keys[i] = sentinel
        wp.atomic_add(health_count, CODE_NONFINITE, 1)
        wp.atomic_min(health_first, CODE_NONFINITE, i)
        return
    ix = int(wp.floor((p[0] - lo[0]) * inv_cell))
    iy = int(wp.floor((p[1] - lo[1]) * inv_cell))
    iz = int(wp.floor((p[2] - lo[2]) * inv_cell))
    if ix < 0 or iy < 0 or iz < 0 or ix >= nx or iy >= ny or iz >= nz:
        if k >= 0 or k <= INLET_FIRST:
            if k != BUFFER:  # a level's buffer site that its zone carried past the box stays, in the edge cell (sph.vres)
                wp.atomic_add(health_count, CODE_BODY_LEFT, 1)
                wp.atomic_min(health_first, CODE_BODY_LEFT, i)
            ix = wp.clamp(ix, 0, nx - 1)
            iy = wp.clamp(iy, 0, ny - 1)
            iz = wp.clamp(iz, 0, nz - 1)
        else:
            kind[i] = REMOVED
            keys[i] = sentinel
            wp.atomic_add(removed, 0, 1)
            return
    key = ix + nx * (iy + ny * iz)
    if k < 0:  # fluid and inlet buffers share the fluid region
        key += n_cells
    keys[i] = key


@wp.kernel
def fill_cell_starts(keys: wp.array(dtype=int), n: int, n_keys: int, cell_start: wp.array(dtype=int)):
    """cell_start[k] = first sorted index with key >= k, for k in [0, n_keys], one thread per
    particle: each writes the keys from its predecessor's (exclusive) to its own, so the
    empty cells of a gap fall to the particle after it — O(n + n_keys) in all, the CPU's way."""
    i = wp.tid()
    k = wp.min(keys[i], n_keys)
    prev = int(-1)
    if i > 0:
        prev = wp.min(keys[i - 1], n_keys)
    for c in range(prev + 1, k + 1):
        cell_start[c] = i
    if i == n - 1:
        for c in range(k + 1, n_keys + 1):
            cell_start[c] = n


@wp.kernel
def search_cell_starts(keys: wp.array(dtype=int), n: int, cell_start: wp.array(dtype=int)):
    """cell_start[k] = first sorted index with key >= k, one thread per key: a binary search of
    the sorted keys (log2 n reads), the GPU's way — no thread loops over a gap of empty cells."""
    c = wp.tid()
    lo = int(0)
    hi = n
    while lo < hi:
        mid = (lo + hi) // 2
        if keys[mid] < c:
            lo = mid + 1
        else:
            hi = mid
    cell_start[c] = lo


@wp.kernel
def gather(src: wp.array(dtype=Any), order: wp.array(dtype=int), dst: wp.array(dtype=Any)):
    """dst[i] = src[order[i]]."""
    i = wp.tid()
    dst[i] = src[order[i]]


class CellList:
    """Sorts a set of per-particle device arrays by cell and exposes ``cell_start``.

    Parameters
    ----------
    grid : CellGrid
        The cells.
    capacity : int
        Number of particle slots.
    device : str
        Warp device.
    scratch : wp.array of vec3d, optional
        ``capacity`` slots the gather may overwrite during every sort (an array of the caller's
        that holds nothing then); None allocates them (24 B a slot).
    """

    def __init__(self, grid: CellGrid, capacity: int, device, scratch=None):
        self.grid = grid
        self.n = capacity
        self.device = wp.get_device(device)
        self.keys = wp.zeros(2 * capacity, dtype=int, device=device)
        self.order = wp.zeros(2 * capacity, dtype=int, device=device)
        self.cell_start = wp.zeros(2 * grid.n_cells + 1, dtype=int, device=device)
        self.removed = wp.zeros(1, dtype=int, device=device)
        if scratch is not None and (scratch.dtype != wp.vec3d or scratch.shape[0] < capacity):
            raise ValueError(f"the sort's scratch must be {capacity} vec3d slots (got {scratch.shape[0]} of {scratch.dtype.__name__})")
        self._scratch = wp.zeros(capacity, dtype=wp.vec3d, device=device) if scratch is None else scratch
        self._views = {}

    def _scratch_like(self, a: wp.array) -> wp.array:
        """A view of the scratch buffer with the dtype of ``a`` (no allocation after the first)."""
        key = a.dtype
        if key not in self._views:
            self._views[key] = wp.array(ptr=self._scratch.ptr, dtype=a.dtype, shape=(self.n,), device=self.device, copy=False)
        return self._views[key]

    def sort(self, pos, kind, arrays, health_count, health_first) -> None:
        """Assign cells, sort, gather ``[pos, kind, *arrays]`` in place and find the cell starts."""
        g = self.grid
        wp.launch(
            assign_cells,
            self.n,
            inputs=[pos, kind, wp.vec3d(*g.lo), wp.float64(1.0 / g.cell), g.dims[0], g.dims[1], g.dims[2]],
            outputs=[self.keys, self.order, self.removed, health_count, health_first],
            device=self.device,
        )
        wp.utils.radix_sort_pairs(self.keys, self.order, self.n)
        for a in (pos, kind, *arrays):
            tmp = self._scratch_like(a)
            wp.launch(gather, self.n, inputs=[a, self.order], outputs=[tmp], device=self.device)
            wp.copy(a, tmp, count=self.n)
        self._find_cell_starts(2 * g.n_cells)

    def _find_cell_starts(self, n_keys: int) -> None:
        """cell_start[k] for k in [0, n_keys] from the sorted keys (the sentinel of removed
        particles is n_keys). On a GPU one thread per key searches the sorted keys; filling
        each gap of empty cells from the particle after it (the CPU's single-pass way) puts a
        serial loop of up to ``n_keys`` cells on one GPU thread, which dominates the step of a
        sparse domain (many more cells than particles). A histogram and prefix scan would do
        too, but Warp's scan allocates and cannot run inside the captured step loop."""
        if self.device.is_cuda:
            wp.launch(search_cell_starts, n_keys + 1, inputs=[self.keys, self.n], outputs=[self.cell_start], device=self.device)
        else:
            wp.launch(fill_cell_starts, self.n, inputs=[self.keys, self.n, n_keys], outputs=[self.cell_start], device=self.device)
