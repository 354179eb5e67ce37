"""`reports.charts`: each chart is written as a PNG from plain data."""

import numpy as np

from reports import charts

PNG = b"\x89PNG"


def test_stability_chart_draws_groups_stops_and_the_band(tmp_path):
    panels = [{"title": "alpha", "labels": ["0.01", "0.1"], "points": [
        {"at": 0, "group": 0, "error": 0.05, "class": "within", "stop": None},
        {"at": 1, "group": 1, "error": None, "class": "stopped", "stop": "nan"}]}]
    path = tmp_path / "s.png"
    charts.stability_chart(panels, ["adami", "dbc"], "walls", {"within": "tab:green", "stopped": "tab:orange"},
                           {"within": 1, "stopped": 1}, 0.15, "a study", path)
    assert path.read_bytes().startswith(PNG)


def test_study_search_and_design_charts(tmp_path):
    charts.error_against_run_time([{"label": "walls = adami", "run_time_s": [1.0, 2.0], "error": [0.1, 0.05]}], "t", tmp_path / "e.png", legend=True)
    charts.search_convergence([(0, 0.5), (1, 0.6)], [(0, 0.5), (1, 0.6)], [2], 0.5, 0.5, "efficiency", "t", tmp_path / "c.png")
    charts.bucket_profiles([{"xy_mm": np.array([[0.0, 0.0], [1.0, 1.0]]), "style": "k--", "label": "start"}], tmp_path / "p.png")
    phi = np.linspace(0.0, 1.0, 11)
    charts.efficiency_against_phi({"phi": [0.4, 0.5], "efficiency": [0.8, 0.85], "label": "SPH"}, {"phi": 0.5, "efficiency": 0.85, "label": "point"},
                                  [{"phi": phi, "efficiency": 4 * phi * (1 - phi), "style": "C1--", "label": "Euler"}], tmp_path / "f.png")
    charts.performance_chart(phi, 4 * phi * (1 - phi), 1e3 * (1 - phi), 0.47, "runner", tmp_path / "r.png")
    for name in ("e", "c", "p", "f", "r"):
        assert (tmp_path / f"{name}.png").read_bytes().startswith(PNG)
