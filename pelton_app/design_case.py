r"""From a design to a simulation: the runner-sector case file of a ``pelton design``.

``pelton design ... --case FILE.toml`` writes a case of kind ``runner`` that ``pelton simulate
FILE.toml`` runs: three of the designed runner's double-cup buckets (its pitch diameter, its
number of buckets, its exit angle β) turning at its speed ratio under one of its jets, in 3D on
the half domain x > 0 with the splitter plane as a mirror (:mod:`pelton_app.cases.bucket_rotating`).

Scale
    At **full scale** the jet is the design's (d_j, V_j). At a **model scale** given by the
    model's jet diameter the geometry shrinks by :math:`\lambda = d_j / d_{j,m}` and the jet
    speed follows Froude similarity, :math:`V_{j,m} = V_j / \sqrt{\lambda}` (the free-surface
    flow in the bucket keeps its Froude number :math:`V_j / \sqrt{g d_j}`, and φ and β are
    kept, so the efficiency is the full-scale one but for the viscous effects); the Reynolds
    number :math:`V_j d_j / \nu` falls by :math:`\lambda^{3/2}`, and the file states both.
Resolution
    Given in particles across the jet, :math:`d_j / dp` (10 by default: the case's 3D default;
    6 is the coarsest it takes).
Speed ratio
    The design's φ is :func:`analysis.turbine.speed_ratio` on the net head,
    :math:`u/\sqrt{2gH}`; a case is given its jet, not its head, and its φ is the same ratio on
    the jet's own velocity head :math:`V_j^2 / 2g`, i.e. :math:`u / V_j = \varphi / C_v`
    (:func:`analysis.turbine.jet_speed_ratio`).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

SECTOR = 3
"""Buckets of the sector [-] (:data:`pelton_app.cases.runner.SECTOR`)."""
ACROSS = 10.0
"""Default particles across the jet, d_j / dp [-]: the 3D default of the rotating cases."""


class DesignCaseError(ValueError):
    """A case that cannot be made of a design (a scale or resolution out of range); the message
    names the option."""


def runner_case(design, model_jet_diameter: float | None = None, across: float = ACROSS) -> tuple[dict, str]:
    """The runner-sector case of a design, as case-file tables and a comment header.

    Parameters
    ----------
    design : analysis.design.PeltonDesign
        The design.
    model_jet_diameter : float, optional
        The model's jet diameter d_j,m [m] (Froude scale); None for full scale.
    across : float, optional
        Particles across the jet, d_j / dp [-].

    Returns
    -------
    tables : dict
        The case file's tables (``pelton_app.casefile`` validates them).
    header : str
        Comment lines: the design, the scale, its Froude and Reynolds numbers.

    Raises
    ------
    DesignCaseError
        For a model jet that is not a positive length or larger than the design's, or fewer
        than 6 particles across the jet.

    Examples
    --------
    >>> from analysis.design import preliminary_design
    >>> tables, header = runner_case(preliminary_design(500.0, 1.2, jets=2), model_jet_diameter=0.037)
    >>> tables["jet"]["diameter"], round(tables["jet"]["speed"], 2), round(tables["motion"]["phi"], 3), tables["geometry"]["n_buckets"]
    (0.037, 61.87, 0.5, 22)
    >>> tables["resolution"]
    {'dp': 0.0037, 'dim': 3, 'symmetry_plane': True}
    """
    from analysis import turbine
    from analysis.metrics import STANDARD_GRAVITY

    from pelton_app.cases import bucket_rotating

    if isinstance(across, bool) or not isinstance(across, (int, float)) or not math.isfinite(across) or across < bucket_rotating.MIN_ACROSS:
        raise DesignCaseError(f"--across must be at least {bucket_rotating.MIN_ACROSS} particles across the jet (got {across!r})")
    d_full, v_full = design.jet_diameter_m, design.jet_velocity_m_s
    if model_jet_diameter is None:
        scale, d_j, v_j = 1.0, d_full, v_full
    else:
        if isinstance(model_jet_diameter, bool) or not isinstance(model_jet_diameter, (int, float)) or not (
                math.isfinite(model_jet_diameter) and 0.0 < model_jet_diameter <= d_full):
            raise DesignCaseError(f"--model-jet must be a jet diameter in m, above 0 and at most the design's {d_full:.4g} m (got {model_jet_diameter!r})")
        scale = d_full / model_jet_diameter
        d_j, v_j = float(model_jet_diameter), v_full / math.sqrt(scale)
    phi = float(turbine.jet_speed_ratio(design.phi, design.cv))
    nu = design.kinematic_viscosity_m2_s
    froude = v_j / math.sqrt(STANDARD_GRAVITY * d_j)
    reynolds, reynolds_full = v_j * d_j / nu, v_full * d_full / nu
    dp = _round_down(d_j / across)
    tables = {
        "case": {"kind": "runner", "description": f"sector of {SECTOR} buckets of the designed runner (D = {design.pitch_diameter_m:.4g} m, "
                                                   f"{design.n_buckets} buckets, H = {design.head_m:g} m)"
                                                   + ("" if scale == 1.0 else f" at model scale 1:{scale:.4g} (Froude)")},
        "geometry": {"preset": "double-cup", "pitch_ratio": float(f"{design.jet_ratio:.5g}"), "n_buckets": design.n_buckets, "sector": SECTOR,
                     "bucket": {"exit_angle": design.beta_deg}},
        "jet": {"speed": float(f"{v_j:.5g}"), "diameter": float(f"{d_j:.5g}"), "profile": "uniform"},
        "motion": {"phi": phi},
        "resolution": {"dp": dp, "dim": 3, "symmetry_plane": True},
        "run": {"snapshot_every": 4, "checkpoint_every": 10},
        "outputs": {"snapshots": True, "kinds": "all"},
    }
    scale_line = ("full scale" if scale == 1.0 else
                  f"model scale 1:{scale:.4g} by Froude similarity: d_j,m = d_j / {scale:.4g}, V_j,m = V_j / {math.sqrt(scale):.4g}, "
                  f"runner speed {design.speed_rpm * math.sqrt(scale):.5g} rpm")
    header = "\n".join([
        f"# A runner sector of pelton design --head {design.head_m:g} --flow {design.flow_m3_s:g} --jets {design.jets} "
        f"(Cv = {design.cv:g}, beta = {design.beta_deg:g} deg, {design.temperature_c:g} degC):",
        f"# D = {design.pitch_diameter_m:.4g} m, d_j = {d_full:.4g} m, V_j = {v_full:.4g} m/s, {design.n_buckets} buckets, "
        f"{design.speed_rpm:.5g} rpm, phi = u/sqrt(2gH) = {design.phi:.4g}.",
        f"# {scale_line}.",
        f"# Jet Froude number V_j/sqrt(g d_j) = {froude:.4g}; Reynolds number V_j d_j/nu = {reynolds:.3e}"
        + ("" if scale == 1.0 else f" (full scale {reynolds_full:.3e})") + ".",
        f"# motion.phi is u/V_j = phi/Cv = {phi:.4g}: the same ratio on the jet's own velocity head V_j^2/2g.",
        f"# {SECTOR} buckets in 3D on the half domain (splitter plane as mirror), d_j/dp = {d_j / dp:.3g}: a GPU run "
        "(pelton simulate FILE --device cuda); resolution.dp sets the cost.",
        "",
    ])
    return tables, header


def _round_down(value: float, digits: int = 4) -> float:
    """``value`` rounded down to ``digits`` significant digits (a spacing no coarser than asked).

    >>> _round_down(0.037 / 6), _round_down(0.0892 / 10)
    (0.006166, 0.00892)
    """
    step = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return float(f"{math.floor(value / step + 1e-9) * step:.{digits}g}")


def write_runner_case(design, path: str | os.PathLike, model_jet_diameter: float | None = None, across: float = ACROSS) -> Path:
    """Write the runner-sector case of a design (:func:`runner_case`), validated as ``pelton
    simulate`` reads it.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    DesignCaseError
        For a scale or resolution out of range, or a design the case does not take (the
        message names the case-file key).
    """
    import tomli_w

    from pelton_app import casefile

    tables, header = runner_case(design, model_jet_diameter, across)
    try:
        casefile.validate(tables)
    except casefile.CaseError as exc:
        raise DesignCaseError(f"the designed runner does not make a case: {exc}") from None
    from pelton_app.run import write_text_atomic

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, header + tomli_w.dumps(tables))
    return path
