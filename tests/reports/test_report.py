"""Reports of a run directory: plots, renders, HTML in headless Chromium, PDF through pdftoppm, the CLI."""

import io
import json
import re
import shutil
import subprocess

import numpy as np
import pytest
from matplotlib.image import imread
from typer.testing import CliRunner

from reports import plots
from reports.html import ReportInputError, key_numbers, read_timeseries, write_report
from reports.render import GEOMETRY_COLOUR, flow_pictures
from tests.reports.rundir import summary, write_run

CHROMIUM = shutil.which("chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A synthetic run directory with its report written once for the module."""
    directory = write_run(tmp_path_factory.mktemp("run") / "jet")
    write_report(directory)
    return directory


def non_white_fraction(image):
    """Fraction of pixels that are not (near) white in an RGB(A) float image."""
    return float(np.mean(np.any(image[..., :3] < 0.94, axis=-1)))


def test_time_series_columns_are_grouped_by_unit_and_health(run_dir):
    table = read_timeseries(run_dir / "timeseries.csv")
    figures = plots.time_histories(table)  # tU_L is only the time rescaled: not drawn
    assert [(p.group.title, p.group.unit, p.group.columns, p.group.health) for p in figures] == [
        ("force", "N", ("force_x_N", "force_y_N"), False),
        ("p stagnation, p wall", "ρU²", ("p_stagnation_rhoU2", "p_wall_rhoU2"), False),
        ("mass fluid", "kg", ("mass_fluid_kg",), True),
        ("fluid particles", "-", ("fluid_particles",), True),
        ("time steps", "-", ("steps",), True),
        ("wall time", "s", ("wall_s",), True),
    ]
    assert all(p.svg.lstrip().startswith("<?xml") and "<svg" in p.svg for p in figures)
    with pytest.raises(ValueError, match="time column 't_s'"):
        plots.time_histories({"force_N": np.zeros(3)})
    with pytest.raises(ValueError, match="force_N differ in length"):
        plots.time_histories({"t_s": np.zeros(3), "force_N": np.zeros(2)})


def test_curves_and_convergence_draw_and_name_bad_entries():
    result = summary()["result"]
    drawn = plots.curves(result["curves"])
    assert [p.title for p in drawn] == ["wall pressure coefficient along the bucket", "film thickness"]
    assert "<svg" in plots.convergence(result["convergence"]["rows"]).svg
    bad_style = {"name": "cp", "series": [{"label": "SPH", "x": [0, 1], "y": [1, 2], "style": "bars"}]}
    with pytest.raises(ValueError, match="curve 'cp', series 'SPH': style must be"):
        plots.curve_figure(bad_style)
    uneven = {"name": "cp", "series": [{"label": "SPH", "x": [0, 1, 2], "y": [1, 2]}]}
    with pytest.raises(ValueError, match="x has 3 values, y has 2"):
        plots.curve_figure(uneven)
    with pytest.raises(ValueError, match="convergence row 1 lacks wall_s"):
        plots.convergence_figure([{"dp": 0.1, "error": 0.1, "wall_s": 1.0}, {"dp": 0.05, "error": 0.05}])


def test_time_series_take_the_units_the_run_states(run_dir):
    table = read_timeseries(run_dir / "timeseries.csv")
    figures = plots.time_histories(table, summary()["presentation"]["units"])
    assert (figures[0].group.title, figures[0].group.unit) == ("force", "N/m")  # 2D: per metre of span


def test_key_numbers_take_scalar_extras_with_references():
    rows = {r["name"]: r for r in key_numbers(summary()["result"])}
    assert set(rows) == {"dim", "walls", "dp", "force_y_N", "mean_ratio"}  # no contract keys, lists, dicts, None
    assert (rows["force_y_N"]["unit"], rows["force_y_N"]["reference"], rows["force_y_N"]["error"]) == ("N", "100", "-1.8 N (-1.80 %)")
    assert rows["dp"]["unit"] == "m" and rows["mean_ratio"]["error"] == ""
    stated = {r["name"]: r for r in key_numbers(summary()["result"], {"force_y_N": "N/m_span"})}
    assert (stated["force_y_N"]["unit"], stated["force_y_N"]["error"]) == ("N/m", "-1.8 N/m (-1.80 %)")


def test_headline_leads_with_the_answer_in_its_units(run_dir):
    html = (run_dir / "report.html").read_text()
    sections = re.findall(r'<section id="([a-z]+)"', html)
    assert sections == ["headline", "histories", "curves", "flow", "convergence", "results", "case", "health", "run", "casefile"]
    headline = html[html.index('<section id="headline">'):html.index('<section id="histories">')]
    assert "plate force" in headline and "<td>N/m</td>" in headline and "-1.8 N/m (-1.80 %)" in headline
    assert "momentum flux ρ Q U0" in headline and "3.40 %" in headline  # the error, relative: in %
    assert "flagged" in headline and "near-wall pressure differs from the probe" in headline and "2D section" in headline
    assert headline.count("<img") == 1 and 'alt="film thickness"' in headline  # the main chart the case names
    run = html[html.index('<section id="run">'):]
    assert "<td>particles at the start (fluid and walls)</td><td>1234</td>" in run  # each count named
    settings = html[html.index('<section id="case">'):html.index('<section id="health">')]
    assert "<td><code>jet.velocity_m_s</code></td><td>5</td><td>m/s</td>" in settings


def test_flow_pictures_show_fluid_in_colour_and_walls_grey(run_dir):
    pictures = flow_pictures(run_dir / "snapshots" / "particles.pvd")
    assert [p.title for p in pictures] == ["pressure at t = 0.02 s", "speed at t = 0.02 s"]
    grey = np.array([int(GEOMETRY_COLOUR[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    images = [imread(io.BytesIO(p.png)) for p in pictures]
    for image in images:
        assert image.shape[:2] == (700, 1100)
        rgb = image[..., :3]
        assert 0.1 < non_white_fraction(image) < 0.9
        assert np.mean(np.all(np.abs(rgb - grey) < 0.03, axis=-1)) > 0.01  # the plate
        saturation = rgb.max(axis=-1) - rgb.min(axis=-1)
        assert np.mean(saturation > 0.3) > 0.02  # coloured fluid
    assert not np.array_equal(images[0], images[1])


def test_report_is_self_contained_with_every_section(run_dir):
    html = (run_dir / "report.html").read_text()
    for section in ("headline", "case", "results", "histories", "curves", "flow", "convergence", "health", "run", "casefile"):
        assert f'<section id="{section}">' in html, section
    links = re.findall(r'(?:src|href)="([^"]*)"', html)
    assert links and all(link.startswith(("data:", "#")) for link in links)
    assert "<link" not in html and "@import" not in html and "<script" not in html
    images = re.findall(r'<img src="data:image/(svg\+xml|png);base64,', html)
    assert images.count("svg+xml") == 2 + 2 + 1 + 4 and images.count("png") == 2
    assert "-1.80 %" in html and "3.40 %" in html and "kind = &#34;jet-plate&#34;" in html
    assert "The run did not finish" not in html


def test_interrupted_run_without_snapshots_or_series(tmp_path):
    directory = write_run(tmp_path / "cut", status="interrupted", convergence=False)
    shutil.rmtree(directory / "snapshots")
    (directory / "timeseries.csv").unlink()
    html = write_report(directory).read_text()
    assert "The run did not finish" in html and "stopped by the user (Ctrl-C)" in html
    for absent in ("flow", "histories", "convergence"):
        assert f'<section id="{absent}">' not in html


def test_bad_run_directories_name_the_problem(tmp_path):
    with pytest.raises(ReportInputError, match="no such folder"):
        write_report(tmp_path / "missing")
    with pytest.raises(ReportInputError, match="has no summary.json"):
        write_report(tmp_path)
    (tmp_path / "summary.json").write_text("[1, 2]")
    with pytest.raises(ReportInputError, match="must hold a JSON object"):
        write_report(tmp_path)
    (tmp_path / "summary.json").write_text(json.dumps({"result": {"curves": [{"name": "cp", "series": [{"x": [1]}]}]}}))
    with pytest.raises(ReportInputError, match="cannot draw the results: curve 'cp'"):
        write_report(tmp_path)
    (tmp_path / "summary.json").write_text(json.dumps({"result": {"force_N": 1.0}, "presentation": {"units": {"force_N": "newtn"}}}))
    with pytest.raises(ReportInputError, match="summary.json's presentation: 'newtn' is not a unit"):
        write_report(tmp_path)
    (tmp_path / "summary.json").write_text("{}")
    (tmp_path / "timeseries.csv").write_text("t_s,force_N\n0.0,1.0\n0.1,abc\n")
    with pytest.raises(ReportInputError, match="line 3, column 'force_N': 'abc' is not a number"):
        write_report(tmp_path)


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
def test_report_in_headless_chromium(run_dir, tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    problems, requests = [], []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: problems.append(str(e)))
            page.on("request", lambda r: requests.append(r.url))
            page.goto((run_dir / "report.html").as_uri(), wait_until="load")
            images = page.evaluate("Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])")
            sections = page.evaluate("Array.from(document.querySelectorAll('section h2')).map(h => h.textContent)")
            tops = page.evaluate("Array.from(document.querySelectorAll('main > section')).map(s => s.getBoundingClientRect().top)")
            first_section_top = page.evaluate("document.querySelector('#headline').getBoundingClientRect().top")
            headline_in_view = page.evaluate("document.querySelector('#headline h2').getBoundingClientRect().bottom") < 900
            shot = tmp_path / "report.png"
            page.screenshot(path=str(shot), full_page=True)
        finally:
            browser.close()
    assert problems == []
    assert headline_in_view  # the answer is on the first screen
    assert all(url.startswith(("file:", "data:")) for url in requests), requests
    assert len(images) == 11 and all(complete and width > 0 for _, complete, width in images), images
    assert sections == ["Result", "Time histories", "Curves", "Flow", "Convergence", "All numbers", "Settings",
                        "Health and conservation", "Run", "Appendix: the case file"]
    assert first_section_top == min(tops), (first_section_top, tops)  # the headline is the first thing below the title
    image = imread(shot)
    assert image.shape[1] == 1200 and image.shape[0] > 3000
    assert non_white_fraction(image) > 0.05


@pytest.mark.skipif(shutil.which("pdftoppm") is None, reason="poppler-utils (pdftoppm) is not installed")
def test_pdf_pages_render(run_dir, tmp_path):
    pytest.importorskip("weasyprint")
    from reports.pdf import write_pdf

    pdf = write_pdf(run_dir)
    assert pdf == run_dir / "report.pdf" and pdf.read_bytes().startswith(b"%PDF")
    subprocess.run(["pdftoppm", "-r", "30", "-png", str(pdf), str(tmp_path / "page")], check=True)
    pages = sorted(tmp_path.glob("page-*.png"))
    assert len(pages) >= 2
    for page in pages:
        image = imread(page)
        assert image.shape[0] > image.shape[1]  # A4 portrait
        assert non_white_fraction(image) > 0.005, page.name
    # page 1 is the answer: the headline and the main chart, the settings come later
    subprocess.run(["pdftoppm", "-r", "30", "-png", "-f", "1", "-l", "1", "-gray", str(pdf), str(tmp_path / "first")], check=True)
    first = imread(next(tmp_path.glob("first-*.png")))
    rows = np.flatnonzero(np.mean(first < 0.5, axis=1) > 0.3)  # the main chart's frame: long dark rows
    assert rows.size, "no chart drawn on page 1"
    if shutil.which("pdftotext"):
        text = subprocess.run(["pdftotext", "-f", "1", "-l", "1", "-layout", str(pdf), "-"], capture_output=True, text=True, check=True).stdout
        assert "Result" in text and "plate force" in text and "N/m" in text and "flagged" in text, text
        assert "Settings" not in text and "Appendix" not in text


@pytest.mark.skipif(shutil.which("pdftotext") is None, reason="poppler-utils (pdftotext) is not installed")
def test_pdf_first_page_holds_a_long_headline_and_the_main_chart(tmp_path):
    """A rotating bucket's headline: seven rows, its long metric, two warnings and a 2D notice
    longer than its own, still with its main chart on page 1."""
    pytest.importorskip("weasyprint")
    from reports.pdf import write_pdf

    directory = write_run(tmp_path / "rotating")
    data = json.loads((directory / "summary.json").read_text())
    result = data["result"]
    result.update(metric="relative deviation of the SPH hydraulic efficiency from Euler's 2 (1 - cos beta) phi (1 - phi) with the measured "
                         "relative outflow angle (phi = 0, held still: of the torque from R M (1 - cos beta))",
                  warnings=["efficiency far from the design theory: η = 0.563 is -43 % from Euler's 0.979 with the bucket's design β = 165° "
                            "at φ = 0.47 (eq. 3.1.6), more than 15 %",
                            "outflow angle far from the design: the water leaves at β = 100.0°, -65.0° from the bucket's design exit angle "
                            "165°, more than 10°"],
                  notices=["2D section: " + "a moving vane checks the scheme's machinery, not the 3D bucket's torque; " * 4])
    for k in range(5):
        result[f"quantity_{k}_N"] = 1.5 * k
        data["presentation"]["headline"].append({"name": f"quantity_{k}_N", "label": f"quantity {k} with a long name", "reference_value": 1.0,
                                                  "against": "a reference with a long description"})
    (directory / "summary.json").write_text(json.dumps(data))
    pdf = write_pdf(directory)
    text = subprocess.run(["pdftotext", "-f", "1", "-l", "1", str(pdf), "-"], capture_output=True, text=True, check=True).stdout
    assert "quantity 4 with a long name" in text and "2D section" in text
    assert "film thickness" in text  # the main chart's caption: the chart is on page 1


def test_pelton_report_command(run_dir, tmp_path):
    from pelton_app.cli import app

    runner = CliRunner()
    bad = runner.invoke(app, ["report", str(tmp_path / "nowhere")])
    assert bad.exit_code == 1
    assert bad.stderr.strip().splitlines() == [f"error: {tmp_path / 'nowhere'} is not a run directory (no such folder)"]
    good = runner.invoke(app, ["report", str(run_dir)])
    assert good.exit_code == 0, good.output
    assert good.stdout.strip() == f"wrote {run_dir / 'report.html'}"


def test_pelton_design_report(tmp_path):
    from pelton_app.cli import app

    path = tmp_path / "out" / "design.html"
    result = CliRunner().invoke(app, ["design", "--json", "--report", str(path)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["files"] == [str(path)] and data["n_buckets"] == 22  # the contract and its example unchanged
    html = path.read_text()
    assert "hydraulic efficiency against φ" in html and "runner torque against φ" in html
    assert html.count('<img src="data:image/svg+xml;base64,') == 2
    assert "<td>0.9249</td>" in html.replace('<td class="num">', "<td>")  # efficiency in the key numbers
    assert '<section id="flow">' not in html and '<section id="health">' not in html
    headline = html[html.index('<section id="headline">'):html.index('<section id="curves">')]
    assert "pitch diameter D" in headline and "<strong>1.223</strong></td><td>m</td>" in headline
    assert "hydraulic efficiency against φ" in headline  # the design's main chart leads
