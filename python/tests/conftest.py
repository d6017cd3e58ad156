"""Shared fixtures: the `flexarm` command of this checkout, which the tests compare with.

The command is built once per session with `cargo build --release -p validate --bin flexarm
-p fmu --lib` (the FMU's shared library beside it)
(from the repository root, honouring CARGO_TARGET_DIR), unless FLEXARM_CLI names a binary.
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]


def _build_cli() -> str:
    """Builds the release `flexarm` binary and returns its path (cargo's artifact message)."""
    output = subprocess.run(
        [
            "cargo",
            "build",
            "--release",
            "--quiet",
            "-p",
            "validate",
            "--bin",
            "flexarm",
            # The FMU's shared library, which `flexarm fmu` finds beside the command.
            "-p",
            "fmu",
            "--lib",
            "--message-format=json",
        ],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    for line in output.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message.get("executable"):
            if message["target"]["name"] == "flexarm":
                return message["executable"]
    raise RuntimeError("cargo built no `flexarm` executable")


class Cli:
    """Runs `flexarm` from the repository root (so that its default spec and experiment files
    are the repository's)."""

    def __init__(self, executable: str):
        self.executable = executable

    def run(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [self.executable, *args], cwd=REPO_ROOT, capture_output=True, text=True
        )

    def stdout(self, *args: str) -> str:
        result = self.run(*args)
        assert result.returncode == 0, result.stderr
        return result.stdout

    def json(self, *args: str):
        return json.loads(self.stdout(*args, "--json"))

    def error(self, *args: str) -> str:
        """The message of a failing command: its stderr without `error: `, exit code 2."""
        result = self.run(*args)
        assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
        assert result.stderr.startswith("error: "), result.stderr
        return result.stderr[len("error: ") :].rstrip("\n")


@pytest.fixture(scope="session")
def cli() -> Cli:
    executable = os.environ.get("FLEXARM_CLI") or _build_cli()
    return Cli(executable)


def numbers(values) -> str:
    """A vector as the CLI's comma-separated argument, every float in round-trip form."""
    return ",".join(repr(float(v)) for v in values)


def assert_agrees(actual, expected, tolerance=1e-12):
    """`actual` equals `expected` to `tolerance` relative to the largest entry of `expected`
    (1 if all are smaller)."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape
    scale = max(1.0, float(np.max(np.abs(expected), initial=0.0)))
    error = float(np.max(np.abs(actual - expected), initial=0.0))
    assert error <= tolerance * scale, f"largest difference {error:.3e} at scale {scale:.3e}"


def random_state(rng, model):
    """A state of the arm within its working range: angles in (-π, π), modal coordinates of
    a few cm, rates up to 2 rad/s and 0.5 modal units/s."""
    n = model.modes_per_link
    q = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-0.03, 0.03, 2 * n)])
    qd = np.concatenate([rng.uniform(-2.0, 2.0, 2), rng.uniform(-0.5, 0.5, 2 * n)])
    return q, qd
