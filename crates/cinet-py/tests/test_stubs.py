"""The type stubs (cinet.pyi, shipped in the wheel) say what the module has:
mypy's stubtest compares every name, signature and default with the runtime."""

import subprocess
import sys
from pathlib import Path


def test_the_stubs_match_the_module():
    allowlist = Path(__file__).with_name("stubtest-allowlist.txt")
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "cinet", "--allowlist", str(allowlist)],
        capture_output=True, text=True, check=False, cwd="/",
    )
    assert done.returncode == 0, done.stdout + done.stderr
