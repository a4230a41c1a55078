"""CONTRIBUTING.md's wave-family example runs as written and takes the family through a gait.

The example runs in a subprocess, so the family it registers never reaches the
registry of the other tests.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

GUIDE = Path(__file__).resolve().parents[1] / "CONTRIBUTING.md"
GAIT = """
from symfish.gait import solve_gait
from symfish.model import load_model
from symfish.waves import wave_for
w = wave_for(0.45, "my-wave", f_hz=0.8)
print(w.params["freq"])
g = solve_gait(load_model("paper_fish"), w, rate_hz=100.0)
m = load_model("paper_fish")
print(g.q.shape[1] == m.n_joints, abs(g.q).max() > 0)
"""


def test_the_wave_family_example_registers_a_family_every_stage_can_use():
    blocks = re.findall(r"```python\n(.*?)```", GUIDE.read_text(), re.S)
    assert len(blocks) == 1
    out = subprocess.run([sys.executable, "-c", blocks[0] + GAIT], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    freq, shape = out.stdout.split("\n")[:2]
    assert float(freq) == 0.8  # the frequency found by its role, not by the name "f"
    assert shape == "True True"  # every joint of the paper fish, and it moves
