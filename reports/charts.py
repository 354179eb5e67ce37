"""Charts of studies, design searches and designs, written as PNG files from plain data.

The app (``pelton_app``) decides what is shown, these functions how: each takes numbers, labels
and colours as lists and mappings, draws one figure with matplotlib's non-interactive ``Agg``
backend and writes it to ``path``.

- :func:`stability_chart`: the classes of a stability matrix over its parameter space, one
  panel per varied setting (``pelton stability``);
- :func:`error_against_run_time`: the error of a study's runs against their run time, log-log
  (``pelton study``);
- :func:`search_convergence`, :func:`bucket_profiles` and :func:`efficiency_against_phi`: a
  design search's objective per evaluation, the start and best bucket profiles, and the best
  design's efficiency curve with Euler's (``pelton optimise``);
- :func:`performance_chart`: a designed runner's efficiency and torque against the peripheral
  velocity factor (``pelton design --curve``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

MARKERS = "osD^v<>"
"""Markers of the groups of a stability chart, in group order."""


def _pyplot():
    """matplotlib's pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def stability_chart(panels: Sequence[Mapping], groups: Sequence[str], group_name: str | None, colours: Mapping[str, str],
                    counts: Mapping[str, int], limit: float | None, title: str, path, stopped: str = "stopped") -> None:
    """The runs of a stability matrix coloured by class, one panel per varied setting.

    In each panel x is the setting's value (its labels in order) and y the run's error on a log
    scale, the tolerance ``limit`` dashed; runs without a positive error sit on a band at the
    top, and ``stopped`` runs are labelled with their stop code. The groups (e.g. the wall
    condition) are told apart by the marker and set side by side.

    Parameters
    ----------
    panels : sequence of mapping
        ``{"title", "labels": [str], "points": [{"at": index into labels, "group": index into
        groups or None, "error": float or None, "class": str, "stop": str or None}]}``.
    groups : sequence of str
        The group values, in marker order (empty: no groups).
    group_name : str or None
        The grouping setting's name, for the legend.
    colours : mapping
        Class -> matplotlib colour.
    counts : mapping
        Class -> runs, in legend order (classes without runs are left out).
    limit : float or None
        The tolerance of the error, drawn dashed (None: not drawn).
    title : str
        The figure's title.
    path : path-like
        PNG file to write.
    stopped : str, optional
        The class whose points carry their stop code.
    """
    plt = _pyplot()
    markers = dict(zip(groups, MARKERS))
    fig, axes = plt.subplots(1, len(panels), figsize=(2.4 * len(panels) + 1.2, 3.8), layout="constrained", squeeze=False, sharey=True)
    finite = [p["error"] for panel in panels for p in panel["points"] if p["error"] is not None and p["error"] > 0]
    top = max(finite + ([limit] if limit is not None else []) + [1e-3]) * 2.5
    for ax, panel in zip(axes[0], panels):
        labels = panel["labels"]
        for p in panel["points"]:
            g = p["group"]
            x = p["at"] + (0.16 * (g - 0.5 * (len(groups) - 1)) if g is not None else 0.0)
            y = p["error"] if p["error"] is not None and p["error"] > 0 else top
            ax.semilogy(x, y, markers.get(groups[g], "o") if g is not None else "o", color=colours[p["class"]], markersize=7, ls="")
            if p["class"] == stopped:
                lift = -10 - 9 * (g if g is not None else 0)
                ax.annotate(p["stop"] or "", (x, y), textcoords="offset points", xytext=(0, lift), ha="center", fontsize="x-small")
        if limit is not None:
            ax.axhline(limit, color="k", lw=0.8, ls="--")
        ax.axhline(top, color="0.6", lw=6, alpha=0.25)
        ax.set_xticks(range(len(labels)), labels, rotation=30, fontsize="small")
        ax.set_xlim(-0.6, len(labels) - 0.4)
        ax.set_title(panel["title"], fontsize="small")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("error [-]; top band: stopped or no answer")
    handles = [plt.Line2D([], [], marker="o", ls="", color=colours[c], label=f"{c} ({n})") for c, n in counts.items() if n]
    handles += [plt.Line2D([], [], marker=markers[g], ls="", color="k", label=f"{group_name} = {g}") for g in groups]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small")
    fig.suptitle(title, fontsize="medium")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def error_against_run_time(series: Sequence[Mapping], title: str, path, legend: bool) -> None:
    """The error of finished runs against their run time (log-log), one colour per series.

    Parameters
    ----------
    series : sequence of mapping
        ``{"label": str or None, "run_time_s": [float], "error": [float]}``, positive numbers.
    title : str
        The figure's title.
    path : path-like
        PNG file to write.
    legend : bool
        Whether to draw the legend of the series' labels.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    for s in series:
        ax.loglog(s["run_time_s"], s["error"], "o", label=s["label"])
    if legend:
        ax.legend(fontsize="small")
    ax.set_title(title, fontsize="medium")
    ax.set_xlabel("run time (solver wall clock) [s]")
    ax.set_ylabel("error [-]")
    ax.grid(True, which="both", alpha=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def search_convergence(evaluated: Sequence[tuple], best_so_far: Sequence[tuple], failed: Sequence[int], failed_at: float,
                       start: float | None, objective: str, title: str, path) -> None:
    """A design search's objective per evaluation and the best so far.

    Parameters
    ----------
    evaluated : sequence of (int, float)
        (evaluation number, objective) of every valid evaluation.
    best_so_far : sequence of (int, float)
        (evaluation number, best objective up to it), drawn as a step line.
    failed : sequence of int
        Numbers of the invalid or failed evaluations, marked at height ``failed_at``.
    failed_at : float
        Height of their marks (the lowest valid objective).
    start : float or None
        The objective of evaluation 0, the start (None: not valid, not marked).
    objective : str
        The objective's name (the y label).
    title : str
        The figure's title.
    path : path-like
        PNG file to write.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    ax.plot([n for n, _ in evaluated], [v for _, v in evaluated], "o", ms=4, label="evaluation")
    if best_so_far:
        ax.step([n for n, _ in best_so_far], [b for _, b in best_so_far], where="post", color="C1", label="best so far")
    if failed:
        ax.plot(list(failed), [failed_at] * len(failed), "x", color="C3", label=f"invalid or failed ({len(failed)})")
    if start is not None:
        ax.plot([0], [start], "s", mfc="none", color="k", ms=8, label="start (preset)")
    ax.set_xlabel("evaluation [-]")
    ax.set_ylabel(objective)
    ax.set_title(title, fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def bucket_profiles(profiles: Sequence[Mapping], path) -> None:
    """Bucket profiles overlaid in the jet plane, in the bucket's frame.

    Parameters
    ----------
    profiles : sequence of mapping
        ``{"xy_mm": array (N, 2) [mm], "style": matplotlib format, "label": str}``.
    path : path-like
        PNG file to write.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    for p in profiles:
        ax.plot(p["xy_mm"][:, 0], p["xy_mm"][:, 1], p["style"], label=p["label"])
    ax.set_aspect("equal")
    ax.set_xlabel("x across the width [mm]")
    ax.set_ylabel("y against the jet [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper center")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def efficiency_against_phi(points: Mapping, marked: Mapping | None, references: Sequence[Mapping], path) -> None:
    """Efficiency against the speed ratio phi = u / V_j: computed points and reference curves.

    Parameters
    ----------
    points : mapping
        ``{"phi": [float], "efficiency": [float], "label": str}``, drawn as points on a line.
    marked : mapping or None
        One point to mark, ``{"phi", "efficiency", "label"}``.
    references : sequence of mapping
        ``{"phi": array, "efficiency": array, "style": matplotlib format, "label": str}``.
    path : path-like
        PNG file to write.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    ax.plot(points["phi"], points["efficiency"], "o-", label=points["label"])
    if marked is not None:
        ax.plot([marked["phi"]], [marked["efficiency"]], "k*", ms=10, label=marked["label"])
    for r in references:
        ax.plot(r["phi"], r["efficiency"], r["style"], label=r["label"])
    ax.set_xlabel("speed ratio φ = u / V_j [-]")
    ax.set_ylabel("hydraulic efficiency [-]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def performance_chart(phi, efficiency, torque_nm, design_phi: float, title: str, path) -> None:
    """A runner's hydraulic efficiency and torque against the peripheral velocity factor.

    Parameters
    ----------
    phi, efficiency, torque_nm : array_like
        Peripheral velocity factor u / sqrt(2 g H) [-], hydraulic efficiency [-], runner torque [N m].
    design_phi : float
        The design point, marked by a dotted line [-].
    title : str
        The figure's title.
    path : path-like
        PNG file to write.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(phi, efficiency, color="C0", label="hydraulic efficiency")
    ax.axvline(design_phi, color="0.5", linestyle=":", label=f"design, phi = {design_phi:.3f}")
    ax.set(xlabel="peripheral velocity factor phi = u / sqrt(2gH) [-]", ylabel="hydraulic efficiency [-]", ylim=(0.0, 1.0), title=title)
    torque_ax = ax.twinx()
    torque_ax.plot(phi, torque_nm / 1e3, color="C1", label="runner torque")
    torque_ax.set(ylabel="runner torque [kN m]", ylim=(0.0, None))
    handles = ax.get_legend_handles_labels()[0] + torque_ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper right")
    fig.savefig(path, dpi=120)
