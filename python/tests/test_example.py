"""examples/python_quickstart.py runs end to end."""

import subprocess
import sys

from conftest import REPO


def test_quickstart(tmp_path):
    out = tmp_path / "qs.png"
    p = subprocess.run(
        [sys.executable, str(REPO / "examples" / "python_quickstart.py"), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    assert "arai-tachi       completed" in p.stdout
    assert "joint-pd" in p.stdout
    assert out.exists() or "matplotlib is not installed" in p.stdout
