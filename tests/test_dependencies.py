"""Every third-party distribution the code imports is declared in pyproject.toml.

A module imported by the five packages but declared nowhere works on a machine where someone
installed it by hand and fails on a user's fresh install. Two checks:

* the static one reads every ``import`` of the five packages (nested and lazy imports included),
  maps each top-level name to its distributions with
  :func:`importlib.metadata.packages_distributions` and requires one of them among pelton's
  declared requirements (read with :func:`importlib.metadata.requires`; an extra of a declared
  requirement, such as ``dask[distributed]``, declares what that extra brings);
* the run-time one imports every module in a fresh interpreter and takes the paths through
  libraries that import optional modules lazily (trimesh's hole filling needs networkx), then
  requires every distribution that was loaded to be a declared requirement or one of theirs,
  followed transitively.
"""

import ast
import importlib.machinery
import importlib.metadata as metadata
import json
import subprocess
import sys
import textwrap
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("analysis", "geometry", "pelton_app", "reports", "sph")
FIRST_PARTY = set(PACKAGES) | {"tests", "conftest"}


def _requirements(distribution, extras=()):
    """The requirements of ``distribution`` that apply with ``extras`` on this interpreter."""
    found = []
    for line in metadata.requires(distribution) or []:
        requirement = Requirement(line)
        marker = requirement.marker
        if marker is None or any(marker.evaluate({"extra": extra}) for extra in (*extras, "")):
            found.append(requirement)
    return found


def declared(extras=()):
    """Canonical names of pelton's direct requirements (and of what their named extras bring)."""
    names = set()
    for requirement in _requirements("pelton", extras):
        names.add(canonicalize_name(requirement.name))
        if requirement.extras:
            names.update(canonicalize_name(r.name) for r in _requirements(requirement.name, requirement.extras)
                         if r.marker is not None)
    return names


def closure(extras=()):
    """Canonical names of every distribution pelton's requirements bring in, transitively."""
    seen = set()
    stack = [(r.name, tuple(r.extras)) for r in _requirements("pelton", extras)]
    while stack:
        name, wanted = stack.pop()
        key = (canonicalize_name(name), wanted)
        if key in seen:
            continue
        seen.add(key)
        try:
            stack.extend((r.name, tuple(r.extras)) for r in _requirements(name, wanted))
        except metadata.PackageNotFoundError:
            continue
    return {name for name, _ in seen}


def module_owners():
    """Top-level import name -> distributions, extension modules included.

    :func:`importlib.metadata.packages_distributions` infers names from ``.py`` files only (Python
    3.11), which misses a distribution that is one compiled module, such as manifold3d.
    """
    owners = {name: list(dists) for name, dists in metadata.packages_distributions().items()}
    for distribution in metadata.distributions():
        for path in distribution.files or []:
            if len(path.parts) == 1 and any(path.name.endswith(s) for s in importlib.machinery.EXTENSION_SUFFIXES):
                owners.setdefault(path.name.split(".")[0], []).append(distribution.metadata["Name"])
    return owners


def imported_names(path):
    """Top-level names of the absolute imports in one source file."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def third_party(names):
    """The names that are neither the standard library nor pelton's own packages."""
    return {n for n in names if n not in sys.stdlib_module_names and n not in FIRST_PARTY and n != "__future__"}


def test_every_import_of_the_five_packages_is_a_declared_distribution():
    owners = module_owners()
    allowed = declared()
    undeclared = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            for name in third_party(imported_names(path)):
                distributions = {canonicalize_name(d) for d in owners.get(name, [])}
                if not distributions & allowed:
                    where = path.relative_to(ROOT).as_posix()
                    undeclared.setdefault(name, (sorted(distributions) or ["not installed"], where))
    assert not undeclared, "imported but not declared in pyproject.toml: " + "; ".join(
        f"{name} ({', '.join(dists)}; {where})" for name, (dists, where) in sorted(undeclared.items()))


RUNTIME_PROBE = textwrap.dedent("""
    import sys
    at_start = set(sys.modules)
    import importlib, json, pkgutil
    import numpy as np, trimesh
    for package in {packages!r}:
        module = importlib.import_module(package)
        for info in pkgutil.walk_packages(module.__path__, package + "."):
            importlib.import_module(info.name)
    from geometry.mesh import require_solid
    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    require_solid(trimesh.Trimesh(box.vertices, np.vstack([box.faces[:2], box.faces[4:]])), "box.stl")
    print(json.dumps(sorted({{name.split(".")[0] for name in set(sys.modules) - at_start}})))
""")


def test_every_distribution_the_code_loads_at_run_time_is_declared_or_required_by_one():
    probe = RUNTIME_PROBE.format(packages=PACKAGES)
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    loaded = third_party(json.loads(done.stdout.splitlines()[-1]))
    owners = module_owners()
    allowed = closure()
    outside = {name: sorted(owners[name]) for name in loaded
               if name in owners and not {canonicalize_name(d) for d in owners[name]} & allowed}
    assert not outside, f"loaded at run time but required by no declared distribution: {outside}"


def test_the_declared_requirements_are_read():
    # The checks above mean something only if the requirements are read: numpy is the base of all.
    assert {"numpy", "trimesh", "networkx"} <= declared()
    assert "pytest" in declared(("test",)) and "pytest" not in declared()
