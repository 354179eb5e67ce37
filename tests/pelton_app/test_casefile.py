"""Case files: validation (every error path names its key), overrides, the shipped cases, the
keys a case takes from its prepare() signature, the size check, and ``pelton cases``."""

import inspect
import math
import tomllib
import types

import pytest
from typer.testing import CliRunner

from pelton_app import casefile, cases
from pelton_app.cli import app
from pelton_app.cases import dam_break, hydrostatic, jet_plate, tank

HYDRO = '[case]\nkind = "hydrostatic"\n'
JET = '[case]\nkind = "jet-plate"\n'


def error_of(text, overrides=()):
    with pytest.raises(casefile.CaseError) as info:
        casefile.prepare(casefile.parse_case(text, overrides=overrides))
    message = str(info.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(
    "text, expected",
    [
        ('[case]\ndescription = "x"\n', "missing key case.kind"),
        ("[resolution]\ndp = 0.02\n", "missing table [case]"),
        ('[case]\nkind = "hydrostatc"\n', "case.kind: unknown case kind 'hydrostatc' — did you mean hydrostatic?"),
        (HYDRO + "[resolutoin]\ndp = 0.02\n", "unknown table [resolutoin] — did you mean [resolution]?"),
        (JET + "[jet]\nsped = 40.0\n", "unknown key jet.sped — did you mean jet.speed?"),
        (HYDRO + "[physics]\nshepard_evry = 50\n", "unknown key physics.shepard_evry — did you mean physics.shepard_every?"),
        (HYDRO + "[physics]\nwals = 'dbc'\n", "unknown key physics.wals — did you mean physics.walls?"),
        (JET + '[jet]\nspeed = "fast"\n', "jet.speed: Input should be a valid number (got 'fast')"),
        (JET + "[jet]\nspeed = -40.0\n", "jet.speed: must be >= 0.1 m/s (got -40.0)"),
        (JET + "[jet]\nspeed = nan\n", "jet.speed: Input should be a finite number"),
        (HYDRO + "[resolution]\ndp = inf\n", "resolution.dp: Input should be a finite number"),
        (HYDRO + "[resolution]\ndp = 0.0\n", "resolution.dp: must be >= 1e-09 m"),
        (HYDRO + "[resolution]\ndp = true\n", "resolution.dp: Input should be a valid number"),
        (HYDRO + "[resolution]\ndim = 4\n", "resolution.dim: Input should be 2 or 3"),
        (HYDRO + '[physics]\nwalls = "mdbc"\n', "physics.walls: Input should be 'adami' or 'dbc'"),
        (HYDRO + "[physics]\nalpha = -0.1\n", "physics.alpha: must be >= 0"),
        (HYDRO + '[run]\ndevice = "gpu"\n', "run.device: unknown device 'gpu'"),
        (HYDRO + "[run]\nsnapshot_every = 0\n", "run.snapshot_every: must be >= 1"),
        (HYDRO + "[run]\ncheckpoint_every = 1.5\n", "run.checkpoint_every: Input should be a valid integer"),
        (HYDRO + '[outputs]\nkinds = "water"\n', "outputs.kinds: Input should be 'all', 'fluid' or 'boundary'"),
        (HYDRO + "[outputs]\nsnapshots = 1\n", "outputs.snapshots: Input should be a valid boolean"),
        ("jet = 3\n" + HYDRO, "jet: Input should be a valid dictionary"),
        (HYDRO + "[jet]\nspeed = 40.0\n", "jet.speed does not apply to case 'hydrostatic': it takes"),
        (HYDRO + "[motion]\nphi = 0.5\n", "motion.phi does not apply to case 'hydrostatic'"),
        (HYDRO + '[geometry]\npreset = "klemetsen"\n', "geometry.preset does not apply to case 'hydrostatic'"),
        (HYDRO + '[geometry]\npreset = "klemetson"\n', "geometry.preset: unknown preset 'klemetson' — did you mean klemetsen?"),
        (HYDRO + "[geometry]\nbucket = {exit_angel = 10.0}\n", "geometry.bucket: unknown bucket dimension 'exit_angel' — did you mean exit_angle?"),
        (HYDRO + "[motion]\nphi = 0.5\nrpm = 300.0\n", "motion: give motion.phi or motion.rpm, not both"),
        (HYDRO + "[physics]\nviscosity = 0.1\n", "physics.viscosity must be a table {nu, sps} of the laminar viscosity: the artificial viscosity is set by alpha"),
        (HYDRO + "[physics]\nviscosity = {nu = -1.0}\n", "physics.viscosity: kinematic viscosity nu must be >= 0"),
        (HYDRO + "[physics]\nshepard_every = -3\n", "physics.shepard_every"),
        (HYDRO + '[physics]\ndensity_diffusion = "yes"\n', "physics.density_diffusion must be false, true, a delta"),
        (HYDRO + '[physics]\nriemann = "yes"\n', "physics.riemann must be false, true, a limiter or a table {limiter, wall, wall_limiter, wall_limiter_where}"),
        (HYDRO + '[physics]\nriemann = {eta = 3.0}\n', "physics.riemann takes the keys limiter"),
        (HYDRO + "[resolution]\ndp = 0.03\n", "resolution.dp: dp = 0.03 m does not divide the water depth (0.4 m)"),
        (HYDRO + "[resolution]\ndp = 0.2\n", "resolution.dp: dp = 0.2 m is too coarse"),
        ('[case]\nkind = "dam-break"\n[resolution]\ndim = 3\n', "resolution.dim: dim = 3 is not available for this case"),
        (JET + "[run]\nt_end = 5.0\n", "run.t_end: t_end = 5.0 L/U0 ends before the window"),
        (HYDRO + "[run]\nt_end = 0.1\noutput_every = 0.5\n", "run.output_every: output_every = 0.5 s is longer than the run"),
        (HYDRO + '[run]\ndevice = "cuda:7"\n', "run.device: device 'cuda:7' is not available"),
        (HYDRO + "[resolution]\ndp = 4e-6\n", "resolution.dp: dp = 4e-06 m gives at least about 1e+10 particles"),
        ("[case\nkind = 1\n", "case file is not valid TOML"),
    ],
)
def test_each_error_names_its_key(text, expected):
    assert expected in error_of(text)


def test_size_is_checked_on_the_scene_before_the_solver(monkeypatch):
    # the floor from EXTENTS passes; the scene's exact slot count (fluid, walls) does not
    monkeypatch.setattr(casefile, "available_memory", lambda device: 100 * casefile.BYTES_PER_PARTICLE)
    message = error_of(HYDRO + "[resolution]\ndp = 0.04\n")
    assert message.startswith("resolution.dp: dp = 0.04 m gives about 284 particles, ") and "available on cpu" in message


def test_a_fine_dp_is_sized_from_the_default_scene(monkeypatch):
    # 0.2 m / 0.002 m = 100 across passes the floor (1e4 particles); scaled from the default
    # scene (d/dp = 20, 10x coarser) it is some 10^5 particles: refused before it is built
    monkeypatch.setattr(casefile, "available_memory", lambda device: 50_000 * casefile.BYTES_PER_PARTICLE)
    built = []
    scene = jet_plate.jet_scene
    monkeypatch.setattr(jet_plate, "jet_scene", lambda dim, dp, *args: built.append(dp) or scene(dim, dp, *args))
    message = error_of(JET + "[resolution]\ndp = 0.002\n")
    assert message.startswith("resolution.dp: dp = 0.002 m gives about ") and "particles" in message
    assert built == [jet_plate.DEFAULT_DP[2]]


def test_inlet_slots_are_counted():
    prepared = casefile.prepare(casefile.parse_case(JET + "[resolution]\ndp = 0.05\n[run]\nt_end = 20.2\n"))
    scene = prepared.scene
    from sph import Solver

    assert casefile.particle_slots(prepared) == Solver(scene, prepared.physics).n > scene.n_fluid + scene.n_boundary


def test_overrides_are_dotted_toml_values():
    case = casefile.parse_case(JET, overrides=["resolution.dp=0.05", "physics.walls=dbc", "physics.shepard_every=20", "run.t_end=21", "outputs.snapshots=false"])
    assert case.keywords() == {"walls": "dbc", "dp": 0.05, "t_end": 21, "physics": {"shepard_every": 20}}
    assert case.outputs.snapshots is False
    assert casefile.parse_value("{delta = 0.1}") == {"delta": 0.1} and casefile.parse_value("'text'") == "text"
    for bad, expected in [("resolution.dp", "use --set table.key=value"), ("dp=0.01", "use --set table.key=value"),
                          ("resolution.dp=0.01 0.02", "is not a TOML value"), ("case.kind.x=1", "case.kind is not a table")]:
        with pytest.raises(casefile.CaseError, match="--set") as info:
            casefile.parse_case(HYDRO, overrides=[bad])
        assert expected in str(info.value)
    assert "resolution.dp: must be >= 1e-09 m" in error_of(HYDRO, ["resolution.dp=-1"])


def test_shipped_cases_validate_prepare_and_round_trip():
    shipped = casefile.shipped()
    assert {"hydrostatic", "dam-break", "jet-plate", casefile.DEFAULT_CASE} <= set(shipped)
    for name, path in shipped.items():
        case = casefile.load(name)
        assert case.case.name == name and case.case.description
        assert tomllib.loads(path.read_text())["case"]["kind"] in cases.CASES
        prepared = casefile.prepare(case)
        full = casefile.resolved(case, prepared.settings, prepared.physics, prepared.scene.dim)
        # the resolved case fills in every default and reads back to itself
        assert full.resolution.dp == prepared.settings["dp"] and full.run.device == "cpu"
        # with the physics the run uses: Physics' defaults, the case's PHYSICS, the overrides
        effective = full.to_dict()["effective_physics"]
        assert effective == tank.effective_physics(prepared.physics, prepared.scene.dim)
        assert effective["c0"] == prepared.physics.speed_of_sound and len(effective["gravity"]) == 3
        assert casefile.parse_case(casefile.to_toml(full)).to_dict() == full.to_dict()
        assert casefile.prepare(full).settings == prepared.settings
    jet = casefile.prepare(casefile.load("jet-plate"))
    assert casefile.resolved(casefile.load("jet-plate"), jet.settings, jet.physics, 2).to_dict()["effective_physics"]["gravity"] == [0.0, 0.0, 0.0]
    default = casefile.load(None)
    assert default.case.name == casefile.DEFAULT_CASE and default.kind == "jet-plate" and default.resolution.dim == 2
    with pytest.raises(casefile.CaseError, match="no case file 'jet-plat' and no shipped case of that name — did you mean jet-plate"):
        casefile.load("jet-plat")


def test_keys_come_from_the_prepare_signature(monkeypatch, tmp_path):
    """A new case plugs in by its signature: what it takes is accepted, the rest refused."""

    def prepare(dp=None, device="cpu", walls="adami", dim=None, *, preset="klemetsen", stl=None, stl_units="m", phi=0.0, jet_speed=50.0):
        return types.SimpleNamespace(settings={"dp": dp, "device": device, "walls": walls, "dim": dim, "preset": preset, "phi": phi, "jet_speed": jet_speed})

    module = types.SimpleNamespace(NAME="bucket-x", DIMS=(2,), DEFAULT_DP={2: 0.01}, EXTENTS=((0.1, "bucket"),), prepare=prepare)
    monkeypatch.setitem(cases.CASES, "bucket-x", module)
    base = '[case]\nkind = "bucket-x"\n'
    case = casefile.parse_case(base + '[geometry]\npreset = "double-cup"\n[motion]\nphi = 0.47\n[jet]\nspeed = 80.0\n')
    assert case.keywords() == {"preset": "double-cup", "phi": 0.47, "jet_speed": 80.0}
    assert casefile.case_keys(module) == [k for k, v in casefile.KEYWORDS.items() if v in inspect.signature(prepare).parameters]
    assert "physics.alpha does not apply to case 'bucket-x'" in str(pytest.raises(casefile.CaseError, casefile.parse_case, base + "[physics]\nalpha = 0.1\n").value)
    assert "it takes no Physics overrides" in str(pytest.raises(casefile.CaseError, casefile.parse_case, base + "[physics]\ncfl = 0.1\n").value)
    # STL paths: a missing file, a file that is no mesh, and a real mesh (relative to the case file)
    (tmp_path / "notes.stl").write_text("not a mesh")
    for stl, expected in [("missing.stl", "geometry.stl: "), ("notes.stl", "geometry.stl: ")]:
        with pytest.raises(casefile.CaseError) as info:
            casefile.parse_case(base + f'[geometry]\nstl = "{stl}"\n', base=tmp_path)
        assert str(info.value).startswith(expected) and ("no such file" in str(info.value) or "mesh" in str(info.value) or "triangles" in str(info.value))
    import trimesh

    trimesh.creation.box(extents=(10.0, 10.0, 10.0)).export(tmp_path / "part.stl")
    case = casefile.parse_case(base + '[geometry]\nstl = "part.stl"\nunits = "mm"\n', base=tmp_path)
    assert case.keywords()["stl"] == str((tmp_path / "part.stl").resolve()) and case.keywords()["stl_units"] == "mm"


def test_every_key_is_documented():
    rows = casefile.describe_keys()
    assert all(description for _, description in rows)
    documented = {key for key, _ in rows}
    assert set(casefile.KEYWORDS) <= documented
    # units are stated where a key has one
    text = dict(rows)
    for key, unit in [("jet.speed", "[m/s]"), ("jet.diameter", "[m]"), ("resolution.dp", "[m]"), ("motion.rpm", "[1/min]"), ("motion.phi", "[-]")]:
        assert unit in text[key]


def test_pelton_cases_lists_and_shows():
    runner = CliRunner()
    listing = runner.invoke(app, ["cases"])
    assert listing.exit_code == 0, listing.output
    names = [line.split()[0] for line in listing.stdout.splitlines()]
    assert names == sorted(casefile.shipped()) and any("(default)" in line for line in listing.stdout.splitlines())
    shown = runner.invoke(app, ["cases", "show", "hydrostatic"])
    assert shown.exit_code == 0 and shown.stdout == casefile.shipped()["hydrostatic"].read_text()
    missing = runner.invoke(app, ["cases", "show", "hydrostatik"])
    assert missing.exit_code == 2 and "did you mean hydrostatic" in missing.stderr and len(missing.stderr.strip().splitlines()) == 1
    keys = runner.invoke(app, ["cases", "keys"])
    assert keys.exit_code == 0 and "resolution.dp" in keys.stdout


def test_case_modules_follow_the_protocol():
    for module in cases.CASES.values():
        parameters = inspect.signature(module.prepare).parameters
        assert list(parameters)[:4] == ["dp", "device", "walls", "dim"]
    for module in (hydrostatic, dam_break, jet_plate):
        assert list(module.COLUMNS)[0] == "t_s"
        assert set(inspect.signature(module.run).parameters) <= set(inspect.signature(module.prepare).parameters)
    assert math.isclose(jet_plate.prepare(dp=0.05, t_end=20.2).t_end, 20.2 * jet_plate.GAP / jet_plate.SPEED)
    assert hydrostatic.prepare(dp=0.1).output_every == hydrostatic.T_END
