"""The particle kind codes are one set of plain ints, the same in NumPy and in Warp kernels."""

import numpy as np
import warp as wp

import sph
from sph.kinds import FLUID, INLET_FIRST, REMOVED, inlet_kind


@wp.kernel
def _is_fluid(kind: wp.array(dtype=int), out: wp.array(dtype=int)):
    i = wp.tid()
    out[i] = int(kind[i] == FLUID)


def test_kind_codes_are_plain_ints_exported_from_sph():
    assert (sph.FLUID, sph.REMOVED, sph.INLET_FIRST) == (FLUID, REMOVED, INLET_FIRST) == (-1, -2, -3)
    assert type(sph.FLUID) is int
    assert np.array_equal(np.array([0, -1, -3]) == sph.FLUID, [False, True, False])
    assert [inlet_kind(k) for k in range(3)] == [-3, -4, -5]


def test_kernels_compare_against_the_same_codes():
    kind = np.array([0, FLUID, REMOVED, inlet_kind(1), FLUID], np.int32)
    out = wp.zeros(len(kind), dtype=int, device="cpu")
    wp.launch(_is_fluid, len(kind), inputs=[wp.array(kind, dtype=int, device="cpu")], outputs=[out], device="cpu")
    assert np.array_equal(out.numpy(), kind == FLUID)
