"""``pelton design``: preliminary design of a Pelton turbine from head and flow.

Numbers are read as text and converted here, so that a mistyped value gets one ``error:`` line on
stderr and exit code 2 instead of a usage panel.
"""

import dataclasses
import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from analysis import design as pelton_design
from analysis.water import WaterStateError

EXAMPLE = {"head": 500.0, "flow": 1.2, "jets": 2}
"""The built-in example run when neither --head nor --flow is given."""

_TABLE = (
    ("head_m", "net head", "m", "{:.2f}"),
    ("flow_m3_s", "flow", "m3/s", "{:.4g}"),
    ("jets", "jets", "-", "{}"),
    ("frequency_hz", "grid frequency", "Hz", "{:g}"),
    ("cv", "nozzle velocity coefficient C_v", "-", "{:g}"),
    ("beta_deg", "bucket exit angle beta", "deg", "{:g}"),
    ("temperature_c", "water temperature", "degC", "{:g}"),
    ("density_kg_m3", "water density rho", "kg/m3", "{:.1f}"),
    ("jet_velocity_m_s", "jet velocity", "m/s", "{:.3f}"),
    ("jet_diameter_m", "jet diameter", "m", "{:.4f}"),
    ("jet_reynolds", "jet Reynolds number", "-", "{:.3e}"),
    ("phi", "speed ratio phi = u / sqrt(2 g H)", "-", "{:.4f}"),
    ("phi_jet", "  same on the jet's head, u / V_j (motion.phi)", "-", "{:.4f}"),
    ("bucket_speed_m_s", "bucket speed", "m/s", "{:.3f}"),
    ("speed_target_rpm", "reference speed (de Siervo & Lugaresi)", "rpm", "{:.1f}"),
    ("pole_pairs", "generator pole pairs", "-", "{}"),
    ("speed_rpm", "synchronous speed", "rpm", "{:.2f}"),
    ("pitch_diameter_m", "pitch diameter", "m", "{:.4f}"),
    ("jet_ratio", "jet ratio D/d_j", "-", "{:.2f}"),
    ("bucket_width_m", "bucket width", "m", "{:.4f}"),
    ("n_buckets", "number of buckets", "-", "{}"),
    ("efficiency_hydraulic", "hydraulic efficiency", "-", "{:.4f}"),
    ("hydraulic_power_w", "hydraulic power rho g Q H", "kW", "{:.1f}"),
    ("power_w", "runner power", "kW", "{:.1f}"),
    ("torque_nm", "runner torque", "kN m", "{:.3f}"),
    ("runaway_speed_rpm", "ideal runaway speed", "rpm", "{:.1f}"),
    ("specific_speed", "specific speed n sqrt(P)/H^1.25 (rpm, kW, m)", "-", "{:.2f}"),
    ("specific_speed_per_jet", "  same, per jet", "-", "{:.2f}"),
    ("specific_speed_dimensionless", "dimensionless specific speed", "rad", "{:.4f}"),
    ("specific_speed_nq_per_jet", "n_q = n sqrt(Q)/H^0.75 per jet", "-", "{:.3f}"),
)
_SCALE = {"kW": 1e-3, "kN m": 1e-3}


class CommandInputError(ValueError):
    """A command-line value that cannot be read."""


def _number(option, text, kind=float):
    """Convert the text of an option to a number, or raise CommandInputError naming the option."""
    try:
        return kind(text)
    except ValueError:
        what = "an integer" if kind is int else "a number"
        raise CommandInputError(f"{option} must be {what}, got {text!r}") from None


def _design_inputs(head, flow, jets, frequency, cv, beta, temperature):
    """Keyword arguments of preliminary_design from the option texts (built-in example if no head/flow)."""
    if (head is None) != (flow is None):
        raise CommandInputError("give both --head and --flow, or neither to run the built-in example")
    example = head is None
    inputs = {
        "head": EXAMPLE["head"] if example else _number("--head", head),
        "flow": EXAMPLE["flow"] if example else _number("--flow", flow),
        "jets": _number("--jets", jets, int) if jets is not None else (EXAMPLE["jets"] if example else 1),
        "frequency": _number("--frequency", frequency),
        "temperature_c": _number("--temperature", temperature),
    }
    if cv is not None:
        inputs["cv"] = _number("--cv", cv)
    if beta is not None:
        inputs["beta_deg"] = _number("--beta", beta)
    return inputs


def _write_curve(result, path):
    """Write the efficiency/torque/power curve against phi as CSV and PNG; return both paths."""
    from reports.charts import performance_chart

    curve = pelton_design.performance_curve(result)
    csv_path, png_path = path.with_suffix(".csv"), path.with_suffix(".png")
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    columns = ("phi", "speed_rpm", "efficiency_hydraulic", "torque_nm", "power_w")
    np.savetxt(csv_path, np.column_stack([curve[c] for c in columns]), delimiter=",",
               header=",".join(columns), comments="", fmt="%.8g")
    performance_chart(curve["phi"], curve["efficiency_hydraulic"], curve["torque_nm"], result.phi,
                      f"Pelton runner, H = {result.head_m:g} m, Q = {result.flow_m3_s:g} m3/s, D = {result.pitch_diameter_m:.3f} m", png_path)
    return [csv_path, png_path]


_HEADLINE = (
    ("pitch_diameter_m", "pitch diameter D"), ("jet_diameter_m", "jet diameter d_j"), ("n_buckets", "buckets z"),
    ("speed_rpm", "synchronous speed"), ("pole_pairs", "generator pole pairs"), ("jet_velocity_m_s", "jet velocity V_j"),
    ("phi", "speed ratio φ = u / √(2gH)"), ("efficiency_hydraulic", "hydraulic efficiency η_h"), ("power_w", "runner power P"),
    ("torque_nm", "runner torque T"),
)
"""The rows a design's report opens with."""
_UNITS = {"pitch_diameter_m": "m", "jet_diameter_m": "m", "bucket_width_m": "m", "speed_rpm": "rpm", "speed_target_rpm": "rpm",
          "runaway_speed_rpm": "rpm", "jet_velocity_m_s": "m/s", "bucket_speed_m_s": "m/s", "power_w": "W", "hydraulic_power_w": "W",
          "torque_nm": "N*m", "density_kg_m3": "kg/m**3", "kinematic_viscosity_m2_s": "m**2/s"}
"""Units (pint text) of a design's numbers in its report."""

_INPUT_FIELDS = ("head_m", "flow_m3_s", "jets", "frequency_hz", "temperature_c", "cv", "beta_deg")
"""Fields of a design that echo its inputs: the report's settings rather than its results."""


def _design_summary(result):
    """A report summary of a design: its inputs as settings, its numbers, efficiency and torque against phi."""
    import platform
    from importlib.metadata import version

    curve = pelton_design.performance_curve(result)
    values = dataclasses.asdict(result)
    phi_label = "peripheral velocity factor φ = u / √(2gH) [-]"
    notes = " ".join(f"Warning: {w}." for w in result.warnings)
    return {
        "case": "design",
        "name": f"Pelton turbine for H = {result.head_m:g} m, Q = {result.flow_m3_s:g} m³/s",
        "description": "Preliminary design from Euler turbine theory (Furnes 2013, §3.1): jets, speed, runner "
                       f"size, power and torque. {notes}".strip(),
        "settings": {name: values[name] for name in _INPUT_FIELDS},
        "result": {
            **{k: v for k, v in values.items() if isinstance(v, (int, float)) and k not in _INPUT_FIELDS},
            "curves": [
                {"name": "efficiency_phi", "title": "hydraulic efficiency against φ (runner held, speed varied)",
                 "x_label": phi_label, "y_label": "hydraulic efficiency η_h [-]",
                 "series": [{"label": "Euler theory", "x": curve["phi"].tolist(),
                             "y": curve["efficiency_hydraulic"].tolist()},
                            {"label": f"design, φ = {result.phi:.3f}", "x": [result.phi],
                             "y": [result.efficiency_hydraulic], "style": "points"}]},
                {"name": "torque_phi", "title": "runner torque against φ",
                 "x_label": phi_label, "y_label": "runner torque T [kN m]",
                 "series": [{"label": "Euler theory", "x": curve["phi"].tolist(),
                             "y": (curve["torque_nm"] / 1e3).tolist()},
                            {"label": "design", "x": [result.phi], "y": [result.torque_nm / 1e3],
                             "style": "points"}]},
            ],
        },
        "versions": {"pelton": version("pelton"), "python": platform.python_version(), "numpy": np.__version__},
        "presentation": {
            "headline": [{"name": name, "label": label} for name, label in _HEADLINE],
            "units": _UNITS,
            "main_chart": "efficiency_phi",
            "settings_units": {"head_m": "m", "flow_m3_s": "m**3/s", "frequency_hz": "Hz", "temperature_c": "degC", "cv": "", "beta_deg": "deg"},
        },
    }


def _write_report(result, path):
    """Write the HTML report of a design (the run report's template); return its path."""
    from reports.html import write_summary_report

    return write_summary_report(_design_summary(result), path)


def _write_stl(result, out_dir):
    """Write the runner geometry of the design as STL files through the geometry package."""
    from geometry.design_export import write_design_stl

    return write_design_stl(
        out_dir,
        jet_diameter_m=result.jet_diameter_m,
        pitch_diameter_m=result.pitch_diameter_m,
        n_buckets=result.n_buckets,
        bucket_width_m=result.bucket_width_m,
    )


def _values(result):
    """The design's numbers: its fields and φ on the jet's own head (:func:`analysis.turbine.jet_speed_ratio`)."""
    from analysis.turbine import jet_speed_ratio

    values = dataclasses.asdict(result)
    values["phi_jet"] = float(jet_speed_ratio(result.phi, result.cv))
    return values


def _table(result):
    """Readable text table of a design."""
    values = _values(result)
    lines = [f"{label:<46} {fmt.format(values[key] * _SCALE.get(unit, 1)):>14}  {unit}"
             for key, label, unit, fmt in _TABLE]
    return "\n".join(lines)


HeadOption = Annotated[str | None, typer.Option("--head", metavar="M", help="Net head at the nozzles (m).")]
FlowOption = Annotated[str | None, typer.Option("--flow", metavar="M3S", help="Total flow of all jets (m3/s).")]
JetsOption = Annotated[
    str | None,
    typer.Option("--jets", metavar="Z", help="Number of jets, 1-6; 1 by default, 2 in the built-in example."),
]
FrequencyOption = Annotated[str, typer.Option("--frequency", metavar="HZ", help="Grid frequency, 50 or 60 (Hz).")]
CvOption = Annotated[
    str | None,
    typer.Option("--cv", metavar="CV", help=f"Nozzle velocity coefficient (-); {pelton_design.DEFAULT_CV} by default."),
]
BetaOption = Annotated[
    str | None,
    typer.Option(
        "--beta", metavar="DEG", help=f"Bucket exit angle (deg); {pelton_design.DEFAULT_BETA_DEG:g} by default."
    ),
]
TemperatureOption = Annotated[str, typer.Option("--temperature", metavar="DEGC", help="Water temperature (degC).")]
JsonOption = Annotated[bool, typer.Option("--json", help="Print one JSON object (SI units) instead of a table.")]
CurveOption = Annotated[
    Path | None,
    typer.Option("--curve", metavar="FILE", help="Write efficiency and torque against phi to FILE.csv and FILE.png."),
]
ReportOption = Annotated[
    Path | None,
    typer.Option("--report", metavar="FILE", help="Write an HTML report of the design (key numbers, curves) to FILE."),
]
CaseOption = Annotated[
    Path | None,
    typer.Option("--case", metavar="FILE", help="Write a runner-sector case file (3 buckets, 3D, half domain) that pelton simulate FILE runs."),
]
ModelJetOption = Annotated[
    str | None,
    typer.Option("--model-jet", metavar="M", help="With --case: the model's jet diameter (m), Froude-scaled; full scale if omitted."),
]
AcrossOption = Annotated[
    str, typer.Option("--across", metavar="N", help="With --case: particles across the jet, d_j/dp (at least 6).")
]
StlOption = Annotated[
    Path | None, typer.Option("--stl", metavar="DIR", help="Write the runner geometry as STL files into DIR.")
]


def design(
    head: HeadOption = None,
    flow: FlowOption = None,
    jets: JetsOption = None,
    frequency: FrequencyOption = "50",
    cv: CvOption = None,
    beta: BetaOption = None,
    temperature: TemperatureOption = f"{pelton_design.DEFAULT_TEMPERATURE_C:g}",
    as_json: JsonOption = False,
    curve: CurveOption = None,
    stl: StlOption = None,
    report: ReportOption = None,
    case: CaseOption = None,
    model_jet: ModelJetOption = None,
    across: AcrossOption = "10",
):
    """Preliminary design of a Pelton turbine: jets, speed, runner size, power and torque.

    With neither --head nor --flow it designs the built-in example (500 m, 1.2 m3/s, 2 jets, 50 Hz).
    """
    try:
        inputs = _design_inputs(head, flow, jets, frequency, cv, beta, temperature)
        if case is None and model_jet is not None:
            raise CommandInputError("--model-jet scales the case file of --case: give --case FILE.toml too")
        model_jet_m = None if model_jet is None else _number("--model-jet", model_jet)
        across_n = _number("--across", across)
        result = pelton_design.preliminary_design(**inputs)
    except (CommandInputError, pelton_design.DesignError, WaterStateError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2)
    for warning in result.warnings:
        typer.echo(f"warning: {warning}", err=True)

    written = []
    try:
        if curve is not None:
            written += _write_curve(result, curve)
        if stl is not None:
            written += list(_write_stl(result, stl))
        if report is not None:
            written.append(_write_report(result, report))
        if case is not None:
            from pelton_app.design_case import DesignCaseError, write_runner_case

            try:
                written.append(write_runner_case(result, case, model_jet_m, across_n))
            except DesignCaseError as exc:
                typer.echo(f"error: {exc}", err=True)
                raise typer.Exit(2)
    except (OSError, ValueError) as exc:
        typer.echo(f"error: cannot write output files: {exc}", err=True)
        raise typer.Exit(2)

    if as_json:
        typer.echo(json.dumps({**_values(result), "files": [str(p) for p in written]}))
    else:
        typer.echo(_table(result))
        for path in written:
            typer.echo(f"wrote {path}")
