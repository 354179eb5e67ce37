"""Instructions of the interaction kernel's neighbour loops on an H100, counted without a GPU.

Compiles the SPHERIC-2 scene's interaction kernel (``pelton bench``'s scheme) for sm_90 through
Warp's ahead-of-time compiler (NVRTC, no driver needed), assembles it with ``ptxas`` and
disassembles it with ``cuobjdump``, then reports, for each combination of ``Physics.row_masks``
and ``Physics.fast_math``, the registers a thread uses and the machine instructions of the loops
that test a candidate and evaluate a pair.

With the divergence model of :func:`warp_passes` (which candidates the 32 threads of a warp walk
together on a perturbed lattice) this predicts the instructions a warp issues per fluid particle
and force evaluation: an estimate to choose what to time, not a timing.

Usage: ``python scripts/pair_loop_sass.py [OUT_DIR]``; needs ``ptxas`` (CUDA toolkit) and
``cuobjdump`` on PATH (the PyPI wheel ``nvidia-cuda-cuobjdump`` carries it).
"""

from __future__ import annotations

import dataclasses
import glob
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ADDRESS = re.compile(r"\s*/\*([0-9a-f]{4,})\*/\s+(.*?)\s*;")


def sass_lines(scheme, out: Path) -> tuple[int, list[tuple[int, str]]]:
    """(registers, [(address, instruction)]) of the interaction kernel of ``scheme`` for sm_90."""
    import warp as wp

    from sph.interaction import make_interaction_kernel

    kernel = make_interaction_kernel(scheme)
    shutil.rmtree(out, ignore_errors=True)
    wp.compile_aot_module(kernel.module, device=None, arch=90, module_dir=str(out), use_ptx=True)
    ptx = glob.glob(str(out / "*.ptx"))[0]
    # NVRTC may write a newer PTX ISA version than the local ptxas reads; the code is the same
    text = re.sub(r"^\.version \d+\.\d+", ".version 8.0", Path(ptx).read_text().rstrip("\0"), count=1, flags=re.M)
    Path(ptx).write_text(text)
    cubin = out / "interaction.cubin"
    done = subprocess.run(["ptxas", "-arch=sm_90", "-v", ptx, "-o", str(cubin)], capture_output=True, text=True, check=True)
    registers = int(re.search(r"Used (\d+) registers", done.stderr).group(1))
    sass = subprocess.run(["cuobjdump", "-sass", str(cubin)], capture_output=True, text=True, check=True).stdout
    lines = [(int(m.group(1), 16), m.group(2)) for m in map(ADDRESS.match, sass.splitlines()) if m]
    return registers, lines


def innermost_loops(lines: list[tuple[int, str]]) -> list[tuple[int, int]]:
    """Address ranges [head, back-branch] of the loops that hold no other loop."""
    loops = []
    for address, ins in lines:
        m = re.search(r"BRA (?:`\()?(0x[0-9a-f]+)", ins)
        if m and int(m.group(1), 16) < address:
            loops.append((int(m.group(1), 16), address))
    return [a for a in loops if not any(b != a and a[0] <= b[0] and b[1] <= a[1] for b in loops)]


def is_support_test(ins: str, support2: float) -> bool:
    """Whether ``ins`` compares with the squared support (a float32 immediate within 1e-6)."""
    if not ins.startswith("FSETP"):
        return False
    return any(abs(float(v) - support2) < 1e-6 * support2 for v in re.findall(r"\b\d+\.\d+(?:e-?\d+)?\b", ins))


def loop_table(lines, support2: float) -> list[dict]:
    """The innermost loops: instructions, support tests (candidates unrolled into one pass of
    the loop) and, where a test branches over the pair terms, the instructions it skips."""
    rows = []
    for head, tail in innermost_loops(lines):
        body = [(a, ins) for a, ins in lines if head <= a <= tail]
        tests = [k for k, (_, ins) in enumerate(body) if is_support_test(ins, support2)]
        row = {"head": hex(head), "instructions": len(body), "support_tests": len(tests)}
        if len(tests) == 1 and tests[0] + 1 < len(body):
            m = re.search(r"BRA (0x[0-9a-f]+)", body[tests[0] + 1][1])
            if m:  # the one-pass loop: the test branches over the pair terms
                skip = int(m.group(1), 16)
                row["pair_instructions"] = sum(body[tests[0] + 1][0] < a < skip for a, _ in body)
        rows.append(row)
    return rows


def issued_per_particle(loops: list[dict], model: dict) -> float:
    """Instructions a warp issues per thread for one fluid particle's candidates: each candidate
    tested, the pair terms run as often as the divergence model says."""
    one_pass = [r for r in loops if "pair_instructions" in r]
    if one_pass:
        r = one_pass[0]
        return model["candidates"] * (r["instructions"] - r["pair_instructions"]) + model["pair_bodies"] * r["pair_instructions"]
    test = [r for r in loops if r["support_tests"] > 0]
    pair = [r for r in loops if r["support_tests"] == 0]
    return model["candidates"] * test[0]["instructions"] / test[0]["support_tests"] + model["pair_bodies"] * pair[-1]["instructions"]


def warp_passes(masks: bool, n: int = 24, warps: int = 200, seed: int = 0) -> dict:
    """Per thread and evaluation: candidates tested and pair bodies a warp runs, on a lattice of
    spacing dp perturbed by 0.05 dp, h = 2 dp, cells of h, sorted by cell as the engine sorts.

    One pass: a warp runs the pair body at every candidate index where any of its threads has a
    neighbour. Two passes (masks): as often as its busiest thread has neighbours, row by row
    and :data:`~sph.neighbour_loop.MASK_BITS` candidates at a time.
    """
    from sph.neighbour_loop import MASK_BITS

    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.5 + rng.normal(0, 0.05, (n**3, 3))
    nc = n // 2
    cell = np.floor(g / 2).astype(int)
    key = cell[:, 0] + nc * (cell[:, 1] + nc * cell[:, 2])
    order = np.argsort(key, kind="stable")
    g, cell, key = g[order], cell[order], key[order]
    starts = np.searchsorted(key, np.arange(nc**3 + 1))
    interior = [w for w in range(0, len(g) - 32, 32) if np.all((cell[w : w + 32] >= 2) & (cell[w : w + 32] < nc - 2))][:warps]
    tested = bodies = pairs = 0.0
    for w in interior:
        for dz in range(-2, 3):
            for dy in range(-2, 3):
                hits = []
                for i in range(w, w + 32):
                    cx, cy, cz = cell[i]
                    b = nc * (cy + dy + nc * (cz + dz))
                    s, e = starts[b + cx - 2], starts[b + cx + 3]
                    hit = (np.sum((g[s:e] - g[i]) ** 2, 1) < 16.0) & (np.arange(s, e) != i)
                    hits.append(hit)
                longest = max(len(h) for h in hits)
                tested += longest
                pairs += sum(h.sum() for h in hits) / 32
                if masks:  # each pass of MASK_BITS candidates as often as its busiest thread has neighbours
                    bodies += sum(max(h[c : c + MASK_BITS].sum() for h in hits) for c in range(0, longest, MASK_BITS))
                else:
                    bodies += sum(any(k < len(h) and h[k] for h in hits) for k in range(longest))
    return {"candidates": tested / len(interior), "pair_bodies": bodies / len(interior), "pairs": pairs / len(interior)}


def main(argv=None) -> None:
    import warp as wp

    wp.config.quiet = True
    from pelton_app.bench import spheric2_dp, spheric2_scene
    from sph.scheme import Scheme

    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path(tempfile.mkdtemp())
    scene, physics = spheric2_scene(spheric2_dp(5000))
    tracked = any(b.track_force for b in scene.bodies)  # the obstacle's load
    base = Scheme.from_physics(physics.replace(integrator="leapfrog"), scene.dim, scene.dp, False, tracked, scene.mirror, cuda=True)
    for masks in (False, True):
        model = warp_passes(masks)
        for fast in (False, True):
            scheme = dataclasses.replace(base, row_masks=masks, fast_math=fast)
            registers, lines = sass_lines(scheme, out / f"m{int(masks)}f{int(fast)}")
            loops = loop_table(lines, scheme.support**2)
            print(json.dumps({"row_masks": masks, "fast_math": fast, "registers": registers, "instructions": len(lines), "innermost_loops": loops, "model": model, "issued_per_particle": issued_per_particle(loops, model)}))


if __name__ == "__main__":
    main()
