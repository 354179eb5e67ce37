"""Bad input, fuzzed (issue 10, item 3): seeded mutations of the shipped case files — wrong types,
missing keys, misspelt keys and tables, zero and negative sizes, NaN and infinity, dp larger than
the geometry or not dividing it, particle counts that would exhaust memory, keys the case does
not take, missing or non-mesh STL paths, impossible Physics overrides, a run that ends before
its window. Each must be refused with one line naming the key: hundreds through the validation
in this process, a few dozen through ``pelton simulate`` in subprocesses, which must exit 2
without a traceback and leave an existing run directory as it was.

(No shipped case takes a jet position yet, so "a jet outside the domain" has no key to mutate;
the bucket cases will add one.)
"""

import copy
import hashlib
import math
import os
import random
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import tomli_w
import tomllib

from pelton_app import casefile

REPO = Path(__file__).resolve().parents[2]
SEED = 20261212
IN_PROCESS = 400
THROUGH_CLI = 24
POSITIVE = ("resolution.dp", "run.t_end", "run.output_every", "jet.speed", "physics.c0_factor", "run.snapshot_every", "run.checkpoint_every")
NOT_TAKEN = {"motion.phi": 0.5, "motion.rpm": 300.0, "geometry.preset": "klemetsen", "geometry.n_buckets": 20, "jet.diameter": 0.1,
             "jet.profile": "measured", "geometry.mirror": True, "geometry.bucket": {"exit_angle": 10.0}}
BAD_ENUMS = {"resolution.dim": [0, 1, 4], "physics.walls": ["mdbc", "slip", ""], "outputs.kinds": ["water", "ALL"],
             "run.device": ["gpu", "cuda:x", "tpu"], "jet.profile": ["parabolic", "Uniform"]}


def shipped():
    return {name: tomllib.loads(path.read_text()) for name, path in casefile.shipped().items()}


def leaves(data):
    """(table, key, value) of every key of a case's tables."""
    return [(t, k, v) for t, table in data.items() if isinstance(table, dict) for k, v in table.items()]


def typo(rng, word):
    """A misspelling: a letter dropped, doubled, swapped or changed."""
    i = rng.randrange(len(word))
    how = rng.choice(("drop", "double", "swap", "change"))
    if how == "drop" and len(word) > 2:
        return word[:i] + word[i + 1:]
    if how == "double":
        return word[:i] + word[i] + word[i:]
    if how == "swap" and i + 1 < len(word) and word[i] != word[i + 1]:
        return word[:i] + word[i + 1] + word[i] + word[i + 2:]
    return word[:i] + rng.choice("aeiouxz") + word[i + 1:]


def known_names(table):
    import dataclasses

    from sph import Physics

    fields = set(casefile.Case.model_fields[table].annotation.model_fields) if table in casefile.Case.model_fields else set()
    return fields | ({f.name for f in dataclasses.fields(Physics)} if table == "physics" else set())


def put(data, key, value):
    table, name = key.split(".")
    data.setdefault(table, {})[name] = value


def extent_and_dim(data):
    """The largest and smallest length dp must divide [m], and the dimension of a case."""
    from pelton_app.cases import CASES

    module = CASES[data["case"]["kind"]]
    dim = data.get("resolution", {}).get("dim", module.DIMS[0])
    lengths = [length for length, _ in module.EXTENTS] or [20.0 * module.DEFAULT_DP[dim]]
    return max(lengths), min(lengths), dim


def mutate(rng, data):
    """One bad mutation of a case: (data, what must appear in the message, kind of mutation)."""
    data = copy.deepcopy(data)
    from pelton_app.cases import CASES

    kinds = ["type", "missing", "typo_key", "typo_table", "non_positive", "nan", "dp_large", "dp_huge", "dp_divide",
             "enum", "not_taken", "stl", "physics", "window", "table_type"]
    if not CASES[data["case"]["kind"]].EXTENTS:  # curved walls on the lattice: any dp divides them
        kinds.remove("dp_divide")
    kind = rng.choice(kinds)
    extent, smallest, dim = extent_and_dim(data)
    if kind == "type":
        table, key, value = rng.choice(leaves(data))
        if isinstance(value, str):
            new = rng.choice([1, 2.5, True, [value], {"a": 1}])
        elif isinstance(value, bool):
            new = rng.choice(["yes", 1, 1.0, [value]])
        else:
            new = rng.choice([str(value), [value], True, {"x": value}])
        data[table][key] = new
        return data, f"{table}.{key}", kind
    if kind == "missing":
        if rng.random() < 0.5:
            del data["case"]["kind"]
            return data, "missing key case.kind", kind
        del data["case"]
        return data, "missing table [case]", kind
    if kind == "typo_key":
        table, key, value = rng.choice(leaves(data))
        wrong = typo(rng, key)
        while wrong in known_names(table):
            wrong = typo(rng, key + "q")
        data[table][wrong] = data[table].pop(key)
        # a misspelt case.kind is also a missing one; either message names the table
        return data, f"{table}.{wrong}" if (table, key) != ("case", "kind") else "case.", kind
    if kind == "typo_table":
        table = rng.choice([t for t in data if t != "case"])
        wrong = typo(rng, table)
        while wrong in casefile.Case.model_fields:
            wrong = typo(rng, table + "q")
        data[wrong] = data.pop(table)
        return data, f"[{wrong}]", kind
    if kind == "non_positive":
        key = rng.choice(POSITIVE + ("physics.alpha",))
        put(data, key, rng.choice([0, -1, -0.5, -1e9]) if key != "physics.alpha" else rng.choice([-0.1, -5.0]))
        return data, key, kind
    if kind == "nan":
        floats = [(t, k) for t, k, v in leaves(data) if isinstance(v, float)]
        table, key = rng.choice(floats)
        data[table][key] = rng.choice([math.nan, math.inf, -math.inf])
        return data, f"{table}.{key}", kind
    if kind == "dp_large":
        put(data, "resolution.dp", rng.choice([1.0, 2.5, 10.0, 1e3]) * smallest)
        return data, "resolution.dp", kind
    if kind == "dp_huge":
        put(data, "resolution.dp", extent / rng.choice([10**5, 10**6, 10**7] if dim == 2 else [10**4, 10**5]))
        return data, "resolution.dp: dp = ", kind
    if kind == "dp_divide":
        put(data, "resolution.dp", smallest / (rng.randint(5, 40) + rng.choice([0.37, 0.5, 0.81])))
        return data, "resolution.dp", kind
    if kind == "enum":
        key = rng.choice(list(BAD_ENUMS))
        put(data, key, rng.choice(BAD_ENUMS[key]))
        return data, key, kind
    if kind == "not_taken":
        from pelton_app.casefile import KEYWORDS, accepted_keywords
        from pelton_app.cases import CASES

        taken = accepted_keywords(CASES[data["case"]["kind"]])
        key = rng.choice([k for k in NOT_TAKEN if KEYWORDS[k] not in taken])
        put(data, key, NOT_TAKEN[key])
        return data, f"{key} does not apply", kind
    if kind == "stl":
        put(data, "geometry.stl", rng.choice(["missing.stl", "/nonexistent/part.stl", "notes.txt", "."]))
        return data, "geometry.stl", kind
    if kind == "physics":
        key, value = rng.choice([("shepard_every", -1), ("shepard_every", "often"), ("cfl", -0.2), ("h_over_dp", 9.0),
                                 ("density_diffusion", "maybe"), ("viscosity", 0.1), ("kernel", "gauss")])
        put(data, f"physics.{key}", value)
        return data, f"physics.{key}", kind
    if kind == "window" and data["case"]["kind"] == "jet-plate":
        put(data, "run.t_end", rng.uniform(0.5, 19.5))
        return data, "run.t_end", kind
    table = rng.choice([t for t in data])
    data[table] = rng.choice([1, "text", [1, 2], True])
    return data, table, "table_type"


def generate(n, seed=SEED):
    rng = random.Random(seed)
    originals = shipped()
    names = sorted(originals)
    return [(name, *mutate(rng, originals[name])) for name in (rng.choice(names) for _ in range(n))]


def test_shipped_cases_are_valid():
    for name, data in shipped().items():
        casefile.prepare(casefile.validate(data))


def test_hundreds_of_mutations_are_refused_naming_the_key(tmp_path):
    (tmp_path / "notes.txt").write_text("not a mesh")
    kinds = {}
    for name, data, expected, kind in generate(IN_PROCESS):
        kinds[kind] = kinds.get(kind, 0) + 1
        with pytest.raises(casefile.CaseError) as info:
            casefile.prepare(casefile.validate(data, base=tmp_path))
        message = str(info.value)
        assert "\n" not in message and expected in message, (name, kind, data, message)
        if kind == "dp_huge":
            assert "particles" in message and "GB" in message and "available" in message
    assert len(kinds) >= 14 and min(kinds.values()) >= 5, kinds


def digest(directory):
    """Hash of every file under ``directory``."""
    return {str(p.relative_to(directory)): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(directory.rglob("*")) if p.is_file()}


def test_mutations_through_the_command_line(tmp_path):
    existing = tmp_path / "existing-run"
    (existing / "snapshots").mkdir(parents=True)
    (existing / "checkpoint").mkdir()
    (existing / "case.toml").write_text(casefile.shipped()["hydrostatic"].read_text())
    (existing / "summary.json").write_text('{"status": "finished"}\n')
    (existing / "snapshots" / "particles_000000.vtp").write_bytes(os.urandom(512))
    (existing / "checkpoint" / "solver.npz").write_bytes(os.urandom(512))
    before = digest(existing)
    jobs = []
    for i, (name, data, expected, kind) in enumerate(generate(THROUGH_CLI, seed=SEED + 1)):
        path = tmp_path / f"bad_{i:02d}.toml"
        path.write_text(tomli_w.dumps(data))
        jobs.append((path, expected, ["--force"] if i % 2 else []))
    env = {**os.environ, "PYTHONPATH": str(REPO)}

    def run(job):
        path, expected, extra = job
        args = [sys.executable, "-m", "pelton_app.cli", "simulate", str(path), "--out", str(existing), *extra]
        return job, subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)

    with ThreadPoolExecutor(4) as pool:
        for (path, expected, extra), done in pool.map(run, jobs):
            # Warp's native library prints one notice of its own on machines without a CUDA driver
            lines = [line for line in done.stderr.splitlines() if not line.startswith("Warp CUDA warning")]
            assert done.returncode == 2, (path.read_text(), done.stderr)
            assert len(lines) == 1 and lines[0].startswith("error: ") and expected in lines[0], (path.read_text(), done.stderr)
            assert "Traceback" not in done.stderr + done.stdout and done.stdout == ""
    assert digest(existing) == before
