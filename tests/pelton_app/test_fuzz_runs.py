"""Fuzzed inputs run as far as they go (issue 25, item 4): seeded mutants of the shipped cases and
of the design inputs, valid or not, taken through everything a run does before it steps (TOML,
validation, the bounds, the scene, the estimate, the solver's allocation) and, for those the
engine's kernels are already built for, a few steps. A mutant must end in a clean one-line
refusal or a run; no other exception (a traceback for the user), no mutant past
:data:`HANG_S` (a hang), no allocation past the run's own estimate and no growth of the process's
memory past :data:`RSS_LIMIT` (a blow-up).

Unlike ``test_fuzz_casefile`` (known-bad mutations, the message checked), these mutations are blind:
extreme numbers (1e-300 to 1e300, zero, negative, 2^63), values scaled by up to 10^±4 or within a
decade, pairs of them, deep nesting, wrong types, Physics overrides at their extremes and the documented presets.
"""

import contextlib
import copy
import math
import random
import signal
import time
import tomllib

import psutil
import pytest
import tomli_w
from typer.testing import CliRunner

from pelton_app import casefile, cost
from pelton_app.cli import app

SEED = 2025
CASE_MUTANTS = 320
DESIGN_MUTANTS = 120
STEPS = 3
"""Time steps each accepted mutant runs (where its kernels are built)."""
NEW_SCHEMES = 2
"""Schemes whose kernels the test may compile (some 20 s each on a CPU), to keep it quick."""
WALL_LIMIT_S = 120.0
"""The estimated wall time past which a mutant is refused (``pelton simulate``'s guard, lowered)."""
MEMORY = 2 * 10**9
"""The memory a mutant may take [B] (the machine's, for the test)."""
HANG_S = 40.0
"""Longest a mutant may take (a kernel build included) [s]."""
RSS_LIMIT = 3 * 10**9
"""Largest growth of the process's resident memory over all mutants [B]."""
EXTREMES = [1e-300, 1e-12, 1e-6, 1e-3, 0.5, 2.0, 1e3, 1e6, 1e12, 1e300, -1.0, 0.0, -0.0]
INTS = [0, -1, 1, 2, 3, 7, 10**3, 10**9, 2**31, 2**63 - 1]
NUMERIC_KEYS = {"jet.speed": float, "jet.diameter": float, "motion.phi": float, "motion.rpm": float, "geometry.pitch_ratio": float,
                "geometry.turning": float, "geometry.n_buckets": int, "geometry.sector": int, "physics.alpha": float,
                "physics.c0_factor": float, "resolution.dp": float, "run.t_end": float, "run.output_every": float,
                "run.snapshot_every": int, "run.checkpoint_every": int}
PHYSICS = {"cfl": float, "h_over_dp": float, "shepard_every": int, "dt_min": float, "rho0": float, "dbc_steps": int, "xsph": float,
           "penetration_allowance": int, "health_every": int}


def shipped():
    return {name: tomllib.loads(path.read_text()) for name, path in casefile.shipped().items()}


def taken(data):
    """The numeric keys the mutant's case takes."""
    from pelton_app.cases import CASES

    module = CASES.get(data.get("case", {}).get("kind"))
    accepted = casefile.accepted_keywords(module) if module else set()
    return [k for k in NUMERIC_KEYS if k.startswith("run.") and k in ("run.snapshot_every", "run.checkpoint_every")
            or casefile.KEYWORDS.get(k) in accepted]


def put(data, key, value):
    table, name = key.split(".")
    node = data.setdefault(table, {})
    if isinstance(node, dict):
        node[name] = value


def number(rng, kind, around=None):
    if kind is int:
        return rng.choice(INTS)
    if around not in (None, 0) and isinstance(around, (int, float)) and rng.random() < 0.5:
        return float(around) * 10.0 ** rng.uniform(-4.0, 4.0)
    return rng.choice(EXTREMES)


def mutate(rng, data):
    """One blind mutation: (TOML text, kind)."""
    data = copy.deepcopy(data)
    kind = rng.choice(["extreme", "extreme", "pair", "scale", "scale", "physics", "nest", "type", "preset"])
    keys = taken(data)
    if kind == "scale":  # within a decade of the shipped value: mostly runs
        key = rng.choice([k for k in keys if NUMERIC_KEYS[k] is float])
        table, name = key.split(".")
        value = data.get(table, {}).get(name)
        put(data, key, (value if isinstance(value, (int, float)) else 1.0) * 10.0 ** rng.uniform(-1.0, 1.0))
    elif kind in ("extreme", "pair"):
        for key in rng.sample(keys, 2 if kind == "pair" else 1):
            table, name = key.split(".")
            put(data, key, number(rng, NUMERIC_KEYS[key], data.get(table, {}).get(name)))
    elif kind == "physics":
        name = rng.choice(list(PHYSICS))
        put(data, f"physics.{name}", number(rng, PHYSICS[name]))
    elif kind == "type":
        key = rng.choice(keys)
        put(data, key, rng.choice(["fast", True, [1.0], {"v": 1.0}, "", "\u00e9" * 10_000]))
    elif kind == "preset":
        put(data, "geometry.preset", rng.choice(["klemetsen", "double-cup"]))
    else:  # nest: arrays or inline tables, past the sane depth and past Python's recursion limit
        table, name = rng.choice(keys).split(".")
        depth = rng.choice([7, 40, 3000])
        value = "[" * depth + "1.0" + "]" * depth if rng.random() < 0.5 else "{a = " * depth + "1.0" + "}" * depth
        data.pop(table, None)
        return tomli_w.dumps(data) + f"\n[{table}]\n{name} = {value}\n", kind
    return tomli_w.dumps(data), kind


class Hang(Exception):
    pass


@contextlib.contextmanager
def deadline(seconds):
    def alarm(signum, frame):
        raise Hang

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def test_blind_case_mutants_are_refused_in_one_line_or_run(tmp_path, monkeypatch):
    """Every mutant is prepared and its solver built; then those of the :data:`NEW_SCHEMES`
    schemes most mutants share (kernels are compiled per scheme) step :data:`STEPS` steps."""
    from collections import Counter

    from sph import HealthError, Solver

    monkeypatch.setattr(casefile, "available_memory", lambda device: MEMORY)
    rng = random.Random(SEED)
    originals = shipped()
    names = sorted(originals)
    tracebacks, hangs, blowups, built, stopped = [], [], [], [], 0
    counts = Counter()
    process = psutil.Process()
    rss0 = process.memory_info().rss

    def attempt(label, text, step):
        """Run one mutant; returns the solver's scheme, or None where it was refused."""
        nonlocal stopped
        start = time.monotonic()
        try:
            with deadline(HANG_S):
                case = casefile.parse_case(text, label, base=tmp_path)
                prepared = casefile.prepare(case, "cpu", max_wall_s=WALL_LIMIT_S)
                solver = Solver(prepared.scene, prepared.physics, device="cpu", cpu_threads=1)
                if solver.device_bytes() > 1.2 * prepared.estimate.bytes:
                    blowups.append((label, solver.device_bytes(), prepared.estimate.bytes, text[:300]))
                if step:
                    solver.run_steps(STEPS)
                return repr(solver.scheme)
        except casefile.CaseError as exc:
            counts["refused"] += 1
            if "\n" in str(exc) or not str(exc):
                tracebacks.append((label, f"not one line: {exc!r}"))
        except HealthError as exc:  # a run stopped by a health check: one line in pelton simulate
            stopped += 1
            if "\n" in str(exc):
                tracebacks.append((label, f"not one line: {exc!r}"))
        except Hang:
            hangs.append((label, text[:300]))
        except Exception as exc:  # noqa: BLE001 - any other exception is a traceback for the user
            tracebacks.append((label, f"{type(exc).__name__}: {exc}"[:300], text[:300]))
        finally:
            if time.monotonic() - start > HANG_S:
                hangs.append((label, text[:300]))
        return None

    for i in range(CASE_MUTANTS):
        name = rng.choice(names)
        text, kind = mutate(rng, originals[name])
        counts[kind] += 1
        scheme = attempt(f"mutant {i} ({name}, {kind})", text, step=False)
        if scheme is not None:
            built.append((i, scheme, text))
    common = {scheme for scheme, _ in Counter(s for _, s, _ in built).most_common(NEW_SCHEMES)}
    ran = [i for i, scheme, text in built if scheme in common and attempt(f"mutant {i}, stepped", text, step=True) is not None]
    growth = process.memory_info().rss - rss0
    print(f"\n{CASE_MUTANTS} case mutants {dict(counts)}: {counts['refused']} refused in one line, {len(built)} built, "
          f"{len(ran)} stepped {STEPS} steps ({stopped} stopped by a health check), {len(tracebacks)} tracebacks, {len(hangs)} hangs, "
          f"{len(blowups)} allocations past the estimate, RSS +{growth / 1e6:.0f} MB")
    assert tracebacks == [] and hangs == [] and blowups == []
    assert growth < RSS_LIMIT
    assert counts["refused"] > CASE_MUTANTS // 3 and len(built) > CASE_MUTANTS // 10 and len(ran) >= 5  # the mutants reach every stage


DESIGN_VALUES = ["1e308", "1e300", "1e-300", "0", "-1", "nan", "inf", "-inf", "abc", "", "3.5", "1e4", "50", "500", "1.2", "10", "2000"]


def test_blind_design_mutants_are_refused_in_one_line_or_designed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rng = random.Random(SEED + 1)
    outcomes = {}
    for _ in range(DESIGN_MUTANTS):
        args = ["design", "--head", rng.choice(DESIGN_VALUES), "--flow", rng.choice(DESIGN_VALUES)]
        for option, values in (("--jets", ["0", "1", "2", "6", "7", "2.5", "-3", "1e9"]), ("--frequency", ["50", "60", "0", "1e308", "nan"]),
                               ("--cv", ["0.97", "1.5", "0", "1e-300"]), ("--beta", ["165", "180", "181", "1e-300"]),
                               ("--temperature", ["20", "-300", "1e308", "99"])):
            if rng.random() < 0.4:
                args += [option, rng.choice(values)]
        if rng.random() < 0.3:
            args.append("--json")
        start = time.monotonic()
        result = CliRunner().invoke(app, args)
        assert time.monotonic() - start < HANG_S, args
        assert result.exception is None or isinstance(result.exception, SystemExit), (args, repr(result.exception))
        errors = [line for line in result.stderr.splitlines() if line.startswith("error")]
        assert result.exit_code in (0, 1, 2), (args, result.output)
        if result.exit_code:
            assert len(errors) == 1 and result.stdout == "", (args, result.output)
        outcomes[result.exit_code] = outcomes.get(result.exit_code, 0) + 1
    print(f"\n{DESIGN_MUTANTS} design mutants: exit codes {outcomes}")
    assert outcomes.get(0, 0) >= 5 and sum(v for k, v in outcomes.items() if k) >= DESIGN_MUTANTS // 2
