"""The kind codes of particles: what each particle slot holds.

Every particle carries an integer ``kind``:

* ``k >= 0``: a boundary particle of body ``k`` (the index of :attr:`sph.Scene.bodies`);
* :data:`FLUID` (-1): a fluid particle;
* :data:`REMOVED` (-2): a free slot (a particle removed from the run, or never filled);
* ``k <= INLET_FIRST`` (-3, -4, ...): a buffer particle of inlet ``INLET_FIRST - k``
  (:func:`inlet_kind`).

The codes are plain Python ints, usable in NumPy comparisons (``fields.kind == FLUID``), and
compile-time constants inside Warp kernels.
"""

from __future__ import annotations

import warp as wp

FLUID = wp.constant(-1)
REMOVED = wp.constant(-2)
INLET_FIRST = wp.constant(-3)


def inlet_kind(k: int) -> int:
    """Kind code of the buffer particles of inlet ``k`` (0, 1, ...)."""
    return INLET_FIRST - k


__all__ = ["FLUID", "INLET_FIRST", "REMOVED", "inlet_kind"]
