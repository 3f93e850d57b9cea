"""Shared helpers of the Python suite: the program to compare with, and a YAML writer.

Run through ctest (test python_pytest), which sets PYTHONPATH to the build
tree's package and FORMTUNE_PROGRAM, FORMTUNE_SOURCE_DIR, FORMTUNE_DATA_DIR.
"""

import json
import math
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("FORMTUNE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
DATA_DIR = Path(os.environ.get("FORMTUNE_DATA_DIR", SOURCE_DIR / "data"))
PROGRAM = Path(os.environ.get("FORMTUNE_PROGRAM", SOURCE_DIR / "build" / "formtune")).resolve()


def yaml_text(value) -> str:
    """A Python value as flow-style YAML, numbers spelled as formtune's dict
    conversion spells them (repr; .nan, .inf), so that a file and a dict hold
    the same scalars and messages quoting them agree."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {yaml_text(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(yaml_text(v) for v in value) + "]"
    raise TypeError(type(value))


def write_yaml(path: Path, value) -> Path:
    path.write_text(yaml_text(value) + "\n")
    return path


class Program:
    """Runs build/formtune and returns (status, stdout, stderr)."""

    def __init__(self, path: Path):
        self.path = path

    def run(self, *args, cwd=None):
        p = subprocess.run([str(self.path), *map(str, args)], capture_output=True, text=True,
                           cwd=cwd, timeout=600)
        return p.returncode, p.stdout, p.stderr

    def json(self, *args, cwd=None):
        status, out, err = self.run(*args, "--json", cwd=cwd)
        assert status == 0, err
        return json.loads(out)

    def input_error(self, *args, cwd=None) -> str:
        """The one-line message of a refused input (exit 2), without the "formtune: " prefix."""
        status, _, err = self.run(*args, cwd=cwd)
        assert status == 2, err
        line = err.strip()
        assert "\n" not in line
        assert line.startswith("formtune: ")
        return line[len("formtune: "):]


@pytest.fixture(scope="session")
def program() -> Program:
    assert PROGRAM.exists(), f"the formtune program is not built: {PROGRAM}"
    return Program(PROGRAM)


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA_DIR
