"""What the tests share: the release `cinet` binary that cargo builds, and
small synthetic corpora written by it."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def cli_path() -> Path:
    """The CLI the bindings are compared against: $CINET_BIN, else target/release/cinet."""
    return Path(os.environ.get("CINET_BIN", ROOT / "target" / "release" / "cinet"))


@pytest.fixture(scope="session")
def cli():
    """Runs `cinet ARGS...` and returns its standard output; a failure fails the test."""
    path = cli_path()
    if not path.exists():
        pytest.fail(f"{path} is missing: build it with `cargo build --release -p cinet-cli`")

    def run(*args) -> str:
        done = subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, check=False
        )
        assert done.returncode == 0, f"cinet {' '.join(map(str, args))}: {done.stderr}"
        return done.stdout

    return run


def json_lines(text: str) -> list:
    """Every line of `text` as JSON."""
    return [json.loads(line) for line in text.splitlines() if line.strip()]


@pytest.fixture(scope="session")
def corpus(cli, tmp_path_factory) -> Path:
    """300 scenes of 40 objects over 3 contexts and 60 objects, written by `cinet synth`."""
    path = tmp_path_factory.mktemp("corpus") / "scenes.jsonl"
    cli("synth", "--contexts", 3, "--scenes", 300, "--objects", 60, "--scene-size", 40,
        "--seed", 5, "--out", path)
    return path
