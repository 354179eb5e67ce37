"""What the runner-sector probes share (``runner_*.py`` in this folder): their positional
arguments and the run they look into, the rotating buckets in 3D on the half domain with the
case's scheme and the spray excluded (``density_out = "exclude"``), as the runner's campaigns run
them (docs/validation.md, "Runner sector (3D)")."""

from __future__ import annotations

import json
from pathlib import Path

FLOAT, INT, TEXT = float, int, str
PATH, OPTIONS = Path, json.loads


def arguments(argv, spec):
    """The positional arguments ``argv``, each converted by its entry of ``spec`` (``(convert,
    default)`` pairs, in order); a missing one takes its default.

    >>> arguments(["10"], [(FLOAT, 6.0), (FLOAT, 0.47), (OPTIONS, {})])
    [10.0, 0.47, {}]
    """
    return [convert(argv[k]) if k < len(argv) else default for k, (convert, default) in enumerate(spec)]


def prepare_sector(across, phi, sector, device="cpu", options=None):
    """The :func:`pelton_app.cases.bucket_rotating.prepare` of the probes: d_j/dp = ``across``,
    speed ratio ``phi``, ``sector`` buckets, on ``device``; ``options`` are further options of
    ``prepare`` (a ``physics`` among them replaces the spray exclusion)."""
    from pelton_app.cases import bucket_rotating

    return bucket_rotating.prepare(dp=bucket_rotating.JET_DIAMETER / across, device=device, dim=3, phi=phi, sector=sector, symmetry_plane=True,
                                   **{"physics": {"density_out": "exclude"}, **(options or {})})
