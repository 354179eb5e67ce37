"""What a verification case returns (the ``pelton verify --json`` contract) and what it refuses."""

import json
from dataclasses import dataclass, field

EXCLUDED_TOLERANCE = 0.01
"""Largest share of a run's fluid particles it may exclude for leaving the density band
(``density_out = "exclude"``) and still be vouched for [-]: the excluded water carries at most
its share of the mass and momentum fluxes, a tenth of the 10 % force tolerances of the cases."""

CONTRACT_KEYS = ("case", "metric", "error", "reference", "wall_s", "particles", "steps", "device")
"""Keys of ``pelton verify CASE --json`` that other tools rely on (ARCHITECTURE.md)."""


class VerifyInputError(ValueError):
    """A verification input (case, dp, dim, walls, device) that cannot be run; the message names it."""


@dataclass
class VerifyResult:
    """Outcome of one verification run.

    Parameters
    ----------
    case : str
        Case name, e.g. ``"hydrostatic"``.
    metric : str
        What ``error`` measures, in words.
    error : float
        The error [-], a fraction (0.01 is 1 %).
    reference : str
        The analytic solution or the publication compared with.
    wall_s : float
        Wall-clock time spent stepping the solver [s]; the first run of a scheme on a machine
        includes Warp's kernel compilation (seconds; cached on disk afterwards).
    particles : int
        Particles in the run, fluid and boundary [-].
    steps : int
        Time steps taken [-].
    device : str
        Warp device that ran it, e.g. ``"cpu"`` or ``"cuda:0"``.
    extras : dict
        Further JSON-serialisable results (``dim``, ``walls``, ``dp``, case-specific checks); they
        may not reuse a contract key.
    """

    case: str
    metric: str
    error: float
    reference: str
    wall_s: float
    particles: int
    steps: int
    device: str
    extras: dict = field(default_factory=dict)

    def __post_init__(self):
        clash = set(self.extras) & set(CONTRACT_KEYS)
        if clash:
            raise ValueError(f"extras may not redefine the contract keys {sorted(clash)}")

    @classmethod
    def of_run(cls, case, metric, reference, error, solver, device, particles, extras):
        """The result of one finished solver run, its wall time and steps read from ``solver``
        (and, where the scheme excludes fluid that leaves the density band, :func:`exclusion_extras`)."""
        if solver.scheme.density_exclude:
            from sph import FLUID

            fluid = int((solver.kind.numpy() == int(FLUID)).sum())
            extras = {**extras, **exclusion_extras(solver.density_excluded, solver.removed, fluid, extras.get("warnings"))}
        return cls(case=case, metric=metric, error=error, reference=reference, wall_s=solver.wall_s, particles=int(particles),
                   steps=solver.steps, device=device, extras=extras)

    @classmethod
    def from_dict(cls, data):
        """The result that :meth:`to_dict` wrote (e.g. read back from a JSON file)."""
        return cls(**{k: data[k] for k in CONTRACT_KEYS}, extras={k: v for k, v in data.items() if k not in CONTRACT_KEYS})

    def to_dict(self) -> dict:
        """The contract keys, in contract order, followed by the extras."""
        contract = {
            "case": self.case,
            "metric": self.metric,
            "error": float(self.error),
            "reference": self.reference,
            "wall_s": float(self.wall_s),
            "particles": int(self.particles),
            "steps": int(self.steps),
            "device": self.device,
        }
        return {**contract, **self.extras}

    def to_json(self) -> str:
        """One line of JSON: :meth:`to_dict` serialised."""
        return json.dumps(self.to_dict())


def exclusion_extras(excluded, removed, fluid, warnings):
    """The density exclusion of a run as result extras, with a warning past :data:`EXCLUDED_TOLERANCE`.

    Parameters
    ----------
    excluded : int
        Fluid particles excluded for leaving the density band [-].
    removed : int
        Fluid particles that left the domain [-].
    fluid : int
        Fluid particles in the run at its end [-].
    warnings : list of str or None
        The case's own warnings (None if it reports none), kept first.

    Returns
    -------
    dict
        ``density_excluded``, ``density_excluded_fraction`` (of every fluid particle the run had)
        and, past the tolerance, ``warnings`` with the exclusion's added.

    Examples
    --------
    >>> exclusion_extras(2, 500, 1498, None)
    {'density_excluded': 2, 'density_excluded_fraction': 0.001}
    >>> exclusion_extras(40, 500, 1460, [])["warnings"][0][:45]
    'water excluded: 40 fluid particles (2 % of th'
    """
    fraction = excluded / max(excluded + removed + fluid, 1)
    out = {"density_excluded": int(excluded), "density_excluded_fraction": fraction}
    if fraction > EXCLUDED_TOLERANCE:
        out["warnings"] = list(warnings or []) + [
            f"water excluded: {excluded} fluid particles ({100 * fraction:.2g} % of the run's) left the density band and were removed, "
            f"more than the {100 * EXCLUDED_TOLERANCE:g} % whose mass and momentum the results may lose"]
    return out
