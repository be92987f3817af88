"""Shared fixtures: the `strider` CLI whose JSON the bindings must equal."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def _cli_path() -> pathlib.Path:
    env = os.environ.get("STRIDER_CLI")
    if env:
        return pathlib.Path(env)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    path = target / "release" / "strider"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-p", "strider"], cwd=REPO, check=True
        )
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs `strider ARGS...`; returns (parsed JSON or None, stderr, exit code)."""
    path = _cli_path()

    def run(*args, expect_ok=True):
        p = subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        if expect_ok:
            assert p.returncode == 0, p.stderr
            return json.loads(p.stdout), p.stderr, p.returncode
        return None, p.stderr.strip(), p.returncode

    return run


def same(a, b, path="$"):
    """Exact equality of JSON-like values (floats compared with ==, bit for bit)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{path}: keys {a.keys()} vs {b.keys()}"
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)) and len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"
