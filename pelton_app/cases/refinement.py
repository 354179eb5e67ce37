"""A case's run with a refinement zone: its own dp inside a box, twice its dp outside.

``refine = [lo, hi]`` (a box [m] in the case's coordinates, ``lo`` and ``hi`` of ``dim``
numbers each; a sweep file's or a campaign's run setting) makes a run of the case at its dp in
the box and at :data:`sph.vres.RATIO` dp elsewhere, the two coupled by
:class:`sph.vres.RefinedSolver`:

* the **fine level** is the case's own run at dp: the scene, the sample and the summary of
  ``prepare(dp=dp, ...)``, so the result reads as that of a uniform run at dp;
* the **coarse level** is the scene of ``prepare(dp=2 dp, ...)`` (the same options): its fluid,
  bodies and inlets outside the box;
* the box is widened to the coarse lattice (its faces on the cell faces of the coarse scene's
  lattice, from the low corner of its domain).
* both levels step with the symplectic integrator (:data:`REFINED_INTEGRATOR`), whatever the
  case's default.

What the case measures must lie in the box: the solver's fields, body loads and probes are the
fine level's (:class:`~sph.vres.RefinedSolver`), so every body whose loads the case tracks must
lie inside it, and its gates and probes too. Where the case's bodies move, the box moves with
them (``lo`` and ``hi`` are where it starts): a translation, as the 2D section of
``bucket-rotating`` and ``runner`` makes, or a rotation, as the buckets of the 3D sector turn
(the transfer moves the water's mass for any rigid motion of the zone, :mod:`sph.vres`).
Refused: bodies moving in different ways, a box that leaves no coarse fluid outside (nothing
to save) or holds no fine fluid. A sweep (``runner``) refines each of its runs with the same box.

The result's ``refine`` extra records the box, the coarse spacing and each level's fluid at the
end, beside the case's own extras.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pelton_app.cases.result import VerifyInputError

KEY = "refine"
"""The run setting that asks for a refinement zone."""
REFINED_INTEGRATOR = "symplectic"
"""The one integrator :class:`sph.vres.RefinedSolver` steps with: a case whose default is
another (the leapfrog of ``jet-plate``, ``bucket-rotating``, ``runner``) takes it for a refined
run; a run that names another is refused."""


@dataclass(frozen=True)
class Refinement:
    """The coarse level of a refined run: the scene at the coarse dp and the zone [m]."""

    coarse: object
    zone: object

    def solver(self, fine_scene, physics, device):
        """The :class:`sph.vres.RefinedSolver` of this zone with ``fine_scene`` inside it."""
        from sph.vres import RefinedSolver

        return RefinedSolver(self.coarse, fine_scene, self.zone, physics, device=device)


def check_box(box, dim: int):
    """The box ``[lo, hi]`` as two float arrays of ``dim`` numbers with hi > lo [m].

    >>> check_box([[0, 0], [1, 0.5]], 2)[1].tolist()
    [1.0, 0.5]
    >>> check_box([[0, 0], [1]], 2)
    Traceback (most recent call last):
    ...
    pelton_app.cases.result.VerifyInputError: refine must be [lo, hi] with 2 coordinates each, lo < hi [m] (got [[0, 0], [1]])
    """
    message = f"{KEY} must be [lo, hi] with {dim} coordinates each, lo < hi [m] (got {box!r})"
    try:
        lo, hi = (np.asarray(corner, dtype=float) for corner in box)
    except (TypeError, ValueError):
        raise VerifyInputError(message) from None
    if lo.shape != (dim,) or hi.shape != (dim,) or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise VerifyInputError(message)
    return lo, hi


def zone_on_lattice(lo, hi, scene, motion=None):
    """The smallest box holding [lo, hi] [m] whose faces lie on the cell faces of the lattice of
    ``scene`` (its dp, from the low corner of its domain), as a :class:`sph.vres.Zone`.

    >>> from sph import Scene
    >>> z = zone_on_lattice(np.array([0.01, 0.0]), np.array([0.5, 0.33]), Scene(dim=2, dp=0.1, domain_lo=(-0.05, -0.05), domain_hi=(1, 1)))
    >>> [round(v, 6) for v in z.lo], [round(v, 6) for v in z.hi]
    ([-0.05, -0.05], [0.55, 0.35])
    """
    from sph.vres import Zone

    origin = np.asarray(scene.domain_lo[: scene.dim], float)
    dp = scene.dp
    k_lo = np.floor((lo - origin) / dp + 1e-9)
    k_hi = np.ceil((hi - origin) / dp - 1e-9)
    return Zone(tuple(float(v) for v in origin + k_lo * dp), tuple(float(v) for v in origin + k_hi * dp), motion)


def prepare(module, kwargs: dict, box):
    """The case's run of ``module.prepare(**kwargs)`` with the refinement zone ``box``.

    Parameters
    ----------
    module : module
        The case module.
    kwargs : dict
        Its ``prepare`` arguments; ``dp`` (None: the case's default for the dimension) is the
        spacing in the zone.
    box : sequence
        ``[lo, hi]`` [m] (:func:`check_box`).

    Returns
    -------
    pelton_app.cases.case.Prepared
        The fine run, with its :class:`Refinement`, its settings holding ``refine`` (the zone
        on the lattice) and a summary that adds the ``refine`` extra.

    Raises
    ------
    VerifyInputError
        For a bad box, a case that cannot be refined, a coarse spacing the case refuses (named
        as such), an integrator the refined solver does not step with, bodies moving in
        different ways, or a box that leaves out a tracked body or holds all or none of the fluid.
    """
    from sph import SceneError
    from sph.kinds import FLUID
    from sph.vres import RATIO, check_inlets

    name = module.NAME
    dim = kwargs.get("dim") or module.DIMS[0]
    lo, hi = check_box(box, dim)
    dp = kwargs.get("dp") or module.DEFAULT_DP[dim]
    fine = module.prepare(**{**kwargs, "dp": dp})
    if fine.physics.integrator != REFINED_INTEGRATOR:
        if "integrator" in (kwargs.get("physics") or {}):
            raise VerifyInputError(f"{KEY}: a refined run steps with the {REFINED_INTEGRATOR} integrator only (got physics.integrator = {fine.physics.integrator!r})")
        fine = replace(fine, physics=fine.physics.replace(integrator=REFINED_INTEGRATOR))  # the case's own default gives way
    try:
        coarse = module.prepare(**{**kwargs, "dp": RATIO * dp})
    except VerifyInputError as exc:
        raise VerifyInputError(f"{KEY}: the coarse level at dp = {RATIO * dp:g} m: {exc}") from None
    zone = zone_on_lattice(lo, hi, coarse.scene, _body_motion(fine.scene))
    try:
        check_inlets(coarse.scene, zone, coarse.physics)
    except SceneError as exc:
        raise VerifyInputError(f"{KEY}: {exc}") from None
    for body in fine.scene.bodies:
        if body.track_force and np.any(zone.depth_inside(body.positions[:, :dim]) <= 0.0):
            raise VerifyInputError(f"{KEY}: body {body.name!r}, whose loads the case measures, reaches outside the zone {list(zone.lo)} to {list(zone.hi)} m")
    inside = zone.depth_inside(coarse.scene.fluid_positions[:, :dim]) > 0.0
    if not inside.any() and not coarse.scene.inlets:
        raise VerifyInputError(f"{KEY}: the zone {list(zone.lo)} to {list(zone.hi)} m holds none of the case's water at the start")
    if inside.all() and not coarse.scene.inlets:
        raise VerifyInputError(f"{KEY}: the zone {list(zone.lo)} to {list(zone.hi)} m holds all of the case's water: run it at dp = {dp:g} m without one")

    def summarise(solver, series):
        result = fine.summarise(solver, series)
        levels = {"lo": list(zone.lo), "hi": list(zone.hi), "dp_coarse": RATIO * dp}
        if not hasattr(solver, "coarse"):  # a uniform solver at the fine dp (a restored run)
            return replace(result, extras={**result.extras, KEY: levels})
        levels.update(fluid_coarse=_count(solver.coarse, FLUID), fluid_fine=_count(solver.fine, FLUID), buffer_sites=list(solver.n_sites))
        live = sum(_count(level, None) for level in solver.levels)  # fluid, walls, buffer sites and inlet buffers of both levels
        return replace(result, particles=live, extras={**result.extras, KEY: levels})

    settings = {**fine.settings, KEY: [list(zone.lo), list(zone.hi)]}
    return replace(fine, summarise=summarise, settings=settings, refinement=Refinement(coarse.scene, zone))


def _body_motion(scene):
    """The one motion of the scene's moving bodies, which the zone then follows (None if no
    body moves); bodies moving differently are refused: one zone cannot follow them all."""
    motions = [b.motion for b in scene.bodies if b.motion is not None]
    if any(m != motions[0] for m in motions[1:]):
        names = [b.name for b in scene.bodies if b.motion is not None]
        raise VerifyInputError(f"{KEY}: bodies {names[0]!r} and {names[1]!r} move differently, and one zone follows one motion")
    return motions[0] if motions else None


def _count(level, kind) -> int:
    """Particles of ``kind`` of a level (None: every live one, all but the free slots)."""
    from sph.kinds import REMOVED

    kinds = level.kind.numpy()
    return int(np.count_nonzero(kinds != int(REMOVED) if kind is None else kinds == int(kind)))
