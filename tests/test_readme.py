"""The README's library example runs as written and says what the README says it prints."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_library_example_runs_and_the_tank_carries_the_water():
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1, "the README holds one Python example"
    done = subprocess.run([sys.executable, "-c", blocks[0]], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    last = done.stdout.strip().splitlines()[-1]
    found = re.fullmatch(r"(\d+) fluid particles; the tank carries ([\d.]+) of the water's weight", last)
    assert found, last
    # hydrostatics: the floor carries the weight of the water above it (the README says 0.99)
    assert found.group(1) == "100" and abs(float(found.group(2)) - 1.0) <= 0.02
    assert "the tank carries " + found.group(2) in text.replace("\n", " ")
