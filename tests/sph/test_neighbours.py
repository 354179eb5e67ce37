"""The cell-sorted neighbour search finds exactly the pairs that brute force finds."""

import numpy as np
import pytest
import warp as wp

from sph import FLUID, Physics
from sph.neighbour_loop import BOUNDARY_REGION, FLUID_REGION, MASK_BITS, TRIM_PAD, make_neighbour_loop, trimmed_neighbour_row
from sph.neighbours import CellGrid, CellList, search_cell_starts
from sph.scheme import Scheme


@wp.struct
class PairCount:
    pairs: int
    pid_sum: int


@wp.func
def count_pair(acc: PairCount, pid: wp.array(dtype=int), j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
    acc.pairs += 1
    acc.pid_sum += pid[j]
    return acc


def count_pairs(scheme):
    """Kernel counting each particle's pairs within the support, and summing their ids, through
    the neighbour loop of ``scheme`` over both regions."""
    loop = make_neighbour_loop(scheme, count_pair)

    @wp.kernel(module="unique", enable_backward=False)
    def count(pos: wp.array(dtype=wp.vec3), keys: wp.array(dtype=int), cell_start: wp.array(dtype=int), nx: int, ny: int, nz: int, lo: wp.vec3, inv_cell: float, pid: wp.array(dtype=int), out: wp.array(dtype=int), pair_sum: wp.array(dtype=int)):
        i = wp.tid()
        acc = PairCount()
        acc = loop(i, pos[i], FLUID_REGION, BOUNDARY_REGION + 1, acc, pid, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        out[i] = acc.pairs
        pair_sum[i] = acc.pid_sum

    return count


@pytest.mark.parametrize("masks", [False, True], ids=["one-pass", "masked"])
@pytest.mark.parametrize("trim", [False, True], ids=["rows", "trimmed"])
@pytest.mark.parametrize("mirror", [False, True], ids=["whole", "mirror"])
@pytest.mark.parametrize("reach", [1, 2])
@pytest.mark.parametrize("dim", [2, 3])
def test_neighbour_loop_visits_the_pairs_that_brute_force_finds(dim, reach, mirror, trim, masks):
    """Every pair within the support once, i itself excluded; with a symmetry plane (x = 0 here)
    also every mirror image within the support, i's own included. With the masks the points
    are denser, so that rows of more candidates than a mask has bits take several masks (2D,
    reach 1: about 100 a row)."""
    rng = np.random.default_rng(1)
    n = 1500 if masks else 400
    pts = rng.uniform(0, 1, (n, 3))
    if dim == 2:
        pts[:, 2] = 0.0
    boundary = rng.uniform(size=n) < 0.3  # a mix of boundary (body 0) and fluid particles
    radius = 0.15
    physics = Physics(c0=1.0, h_over_dp=1.0, cells_per_support=reach, trim_rows=trim, row_masks=masks)
    scheme = Scheme.from_physics(physics, dim, radius / 2, False, False, (0, 0.0) if mirror else None)
    assert scheme.support == radius
    grid = CellGrid.covering((0, 0, 0), (1, 1, 1), scheme.cell, dim)
    cells = CellList(grid, n, "cpu")
    pos = wp.array(pts, dtype=wp.vec3d, device="cpu")
    kind = wp.array(np.where(boundary, 0, int(FLUID)).astype(np.int32), dtype=int, device="cpu")
    pid = wp.array(np.arange(n, dtype=np.int32), dtype=int, device="cpu")
    hc = wp.zeros(5, dtype=int, device="cpu")
    hf = wp.zeros(5, dtype=int, device="cpu")
    cells.sort(pos, kind, [pid], hc, hf)
    keys = cells.keys.numpy()[:n]
    assert np.all(np.diff(keys) >= 0), "particles are sorted by cell"
    assert np.all(kind.numpy()[: boundary.sum()] == 0), "boundary particles come first"
    out = wp.zeros(n, dtype=int, device="cpu")
    psum = wp.zeros(n, dtype=int, device="cpu")
    pos_loop = wp.array(pos.numpy().astype(np.float32), dtype=wp.vec3, device="cpu")  # the loops' float32 positions
    wp.launch(count_pairs(scheme), n, inputs=[pos_loop, cells.keys, cells.cell_start, *grid.dims, wp.vec3(*grid.lo), 1.0 / grid.cell, pid, out, psum], device="cpu")
    sorted_pts = pos_loop.numpy().astype(np.float64)
    ids = pid.numpy()
    d2 = ((sorted_pts[:, None, :] - sorted_pts[None, :, :]) ** 2).sum(-1)
    mask = (d2 < radius**2) & ~np.eye(n, dtype=bool)
    pairs, pid_sums = mask.sum(1), (mask * ids[None, :]).sum(1)
    if mirror:
        images = sorted_pts * (-1.0, 1.0, 1.0)
        image_mask = ((sorted_pts[:, None, :] - images[None, :, :]) ** 2).sum(-1) < radius**2
        assert image_mask.any()
        pairs, pid_sums = pairs + image_mask.sum(1), pid_sums + (image_mask * ids[None, :]).sum(1)
    np.testing.assert_array_equal(out.numpy(), pairs)
    np.testing.assert_array_equal(psum.numpy(), pid_sums)
    assert set(ids) == set(range(n))
    if masks and dim == 2 and reach == 1:
        row = np.diff(cells.cell_start.numpy())[grid.n_cells : 2 * grid.n_cells].reshape(grid.dims[1], grid.dims[0])  # the fluid region
        assert (row[:, :-2] + row[:, 1:-1] + row[:, 2:]).max() > MASK_BITS  # rows of several masks


def test_particles_leaving_the_box_are_removed_and_counted():
    pts = np.array([[0.5, 0.5, 0.0], [1.5, 0.5, 0.0], [0.2, 0.2, 0.0]])
    grid = CellGrid.covering((0, 0, -0.1), (1, 1, 0.1), 0.2, 2)
    cells = CellList(grid, 3, "cpu")
    pos = wp.array(pts, dtype=wp.vec3d, device="cpu")
    kind = wp.array(np.full(3, int(FLUID), np.int32), dtype=int, device="cpu")
    hc = wp.zeros(5, dtype=int, device="cpu")
    hf = wp.zeros(5, dtype=int, device="cpu")
    cells.sort(pos, kind, [], hc, hf)
    assert cells.removed.numpy()[0] == 1
    assert kind.numpy()[-1] == -2  # the removed particle sorts behind the live ones
    assert cells.cell_start.numpy()[-1] == 2


def test_cell_starts_of_a_sparse_grid_are_the_sorted_keys_lower_bounds():
    """A few particles in a grid of 10⁶ cells, some removed: cell_start[k] is the first sorted
    index with key >= k for every k (numpy's searchsorted), the live count at the end — from the
    CPU's gap fill and from the GPU's binary search alike (launched here on the CPU)."""
    rng = np.random.default_rng(3)
    n = 300
    pts = np.concatenate([rng.uniform(0.0, 0.1, (n // 2, 3)), rng.uniform(0.9, 1.0, (n - n // 2, 3))])
    pts[::17] = 5.0  # outside the box: removed
    grid = CellGrid.covering((0, 0, 0), (1, 1, 1), 0.01, 3)
    cells = CellList(grid, n, "cpu")
    pos = wp.array(pts, dtype=wp.vec3d, device="cpu")
    kind_np = np.where(np.arange(n) % 2 == 0, 0, int(FLUID)).astype(np.int32)
    kind_np[::17] = int(FLUID)  # only fluid may leave the box
    kind = wp.array(kind_np, dtype=int, device="cpu")
    hc = wp.zeros(5, dtype=int, device="cpu")
    hf = wp.zeros(5, dtype=int, device="cpu")
    cells.sort(pos, kind, [], hc, hf)
    n_keys = 2 * grid.n_cells
    keys = np.minimum(cells.keys.numpy()[:n], n_keys)
    expected = np.searchsorted(keys, np.arange(n_keys + 1), side="left")
    np.testing.assert_array_equal(cells.cell_start.numpy(), expected)
    assert cells.cell_start.numpy()[-1] == n - len(pts[::17]) == n - cells.removed.numpy()[0]
    searched = wp.zeros(n_keys + 1, dtype=int, device="cpu")
    wp.launch(search_cell_starts, n_keys + 1, inputs=[cells.keys, n], outputs=[searched], device="cpu")
    np.testing.assert_array_equal(searched.numpy(), expected)


@wp.kernel(module="unique", enable_backward=False)
def _row_candidates(pos: wp.array(dtype=wp.vec3), keys: wp.array(dtype=int), cell_start: wp.array(dtype=int), nx: int, ny: int, nz: int, lo: wp.vec3,
                    inv_cell: float, reach: int, rows: int, radius: float, out: wp.array(dtype=int)):
    i = wp.tid()
    n_cells = nx * ny * nz
    cell = keys[i] % n_cells
    u = (pos[i] - lo) * inv_cell
    total = int(0)
    for region in range(2):
        for row in range(rows):
            start, end = trimmed_neighbour_row(cell, row, reach, n_cells * (1 - region), nx, ny, nz, cell_start, u, radius)
            total += end - start
    out[i] = total


@pytest.mark.parametrize("reach", [1, 2])
def test_rows_trimmed_to_the_support_skip_a_quarter_to_a_third_of_the_candidates_in_3d(reach):
    """In 3D the cells of the rows a particle searches hold (2 reach + 1)^3 cells' worth of
    candidates; trimmed to the support they hold about 0.67 of that with cells of edge h (84.2
    of 125 cells, the mean over a particle's place in its cell, by Monte Carlo) and 0.76 with
    cells of edge 2h (20.6 of 27), and the brute-force test above shows no pair within the
    support is lost."""
    rng = np.random.default_rng(3)
    n = 4000
    pts = rng.uniform(0, 1, (n, 3))
    physics = Physics(c0=1.0, h_over_dp=1.0, cells_per_support=reach)
    scheme = Scheme.from_physics(physics, 3, 0.05, False, False, None)
    grid = CellGrid.covering((0, 0, 0), (1, 1, 1), scheme.cell, 3)
    cells = CellList(grid, n, "cpu")
    pos = wp.array(pts, dtype=wp.vec3d, device="cpu")
    kind = wp.array(np.full(n, int(FLUID), np.int32), dtype=int, device="cpu")
    hc = wp.zeros(5, dtype=int, device="cpu")
    hf = wp.zeros(5, dtype=int, device="cpu")
    cells.sort(pos, kind, [], hc, hf)
    pos_loop = wp.array(pos.numpy().astype(np.float32), dtype=wp.vec3, device="cpu")
    out = wp.zeros(n, dtype=int, device="cpu")
    args = [pos_loop, cells.keys, cells.cell_start, *grid.dims, wp.vec3(*grid.lo), 1.0 / grid.cell, reach, (2 * reach + 1) ** 2]
    wp.launch(_row_candidates, n, inputs=[*args, 1e9, out], device="cpu")
    whole = out.numpy().copy()
    wp.launch(_row_candidates, n, inputs=[*args, scheme.support / grid.cell + TRIM_PAD, out], device="cpu")
    trimmed = out.numpy()
    assert np.all(trimmed <= whole)
    sorted_pts = pos.numpy()  # gathered into cell order by the sort
    interior = np.all((sorted_pts > 2 * scheme.support) & (sorted_pts < 1 - 2 * scheme.support), axis=1)
    ratio = trimmed[interior].sum() / whole[interior].sum()
    expected = {1: 20.64 / 27, 2: 84.20 / 125}[reach]
    assert abs(ratio - expected) < 0.03, ratio


def test_masked_rows_step_a_dam_break_as_the_one_pass_loop_does_bit_for_bit():
    """``Physics.row_masks`` changes how a GPU warp runs the loop, not the sums: the SPHERIC-2
    dam break (walls, a load-tracked obstacle, both integrators) steps to the same arrays, bit
    for bit, on the CPU with the masks and without."""
    from pelton_app.bench import spheric2_dp, spheric2_scene
    from sph import Solver

    for integrator in ("symplectic", "leapfrog"):
        states = []
        for masks in (False, True):
            scene, physics = spheric2_scene(spheric2_dp(6000))
            solver = Solver(scene, physics.replace(integrator=integrator, row_masks=masks), device="cpu")
            assert solver.scheme.row_masks == masks
            solver.run_steps(15)
            loads = solver.body_loads()
            states.append((solver.pos.numpy(), solver.vel.numpy(), solver.rho.numpy(), loads.force, loads.time))
        for a, b in zip(*states):
            np.testing.assert_array_equal(a, b)
