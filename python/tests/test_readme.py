"""The README's Python section: its shell commands are the ones `.ci/run` runs, line for line,
and its short example runs and says what it claims; the tour of docs/PYTHON.md runs and says
what it claims."""

import io
import pathlib
import re

import numpy as np

from conftest import REPO_ROOT


def section_blocks(document, heading, language):
    """The fenced blocks of `language` in the section `## heading` of `document`."""
    text = (REPO_ROOT / document).read_text()
    section = text.split(f"## {heading}\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(rf"```{language}\n(.*?)```", section, flags=re.DOTALL)


def readme_blocks(language):
    """The fenced blocks of `language` in the README's section "From Python"."""
    return section_blocks("README.md", "From Python", language)


def run_example(example, filename):
    """Executes `example` and returns its names."""
    names = {}
    exec(compile(example, filename, "exec"), names)
    return names


def test_the_readme_commands_are_what_ci_runs():
    (commands,) = readme_blocks("sh")
    ci = (REPO_ROOT / ".ci" / "run").read_text().splitlines()
    lines = commands.strip().splitlines()
    start = ci.index(lines[0])
    assert ci[start : start + len(lines)] == lines


def test_the_readme_example_runs(cli, tmp_path, monkeypatch, capsys):
    (example,) = readme_blocks("python")
    monkeypatch.chdir(tmp_path)
    names = run_example(example, "README.md")
    assert names["model"].dof == 6 and names["model"].modes_per_link == 2
    assert names["qdd"].shape == (6,)
    a, b, c, d = names["A"], names["B"], names["C"], names["D"]
    assert a.shape == (12, 12) and b.shape == (12, 2) and c.shape == (4, 12) and d.shape == (4, 2)
    run = names["run"]
    assert run["t"].shape == (5001,) and run["q"].shape == (5001, 6)
    # θ at 5 s, bit for bit as `flexarm simulate` writes it for the same arm (columns t, θ1, θ2).
    csv = cli.stdout("simulate", "--payload-kg", "0.1")
    csv = np.loadtxt(io.StringIO(csv), delimiter=",", skiprows=1)
    assert csv.shape[0] == 5001
    assert np.array_equal(csv[-1, 1:3], run["q"][-1, :2])
    assert str(run["q"][-1, :2]) in capsys.readouterr().out


def test_the_python_tour_runs(tmp_path, monkeypatch, capsys):
    (example,) = section_blocks("docs/PYTHON.md", "A tour", "python")
    monkeypatch.chdir(tmp_path)
    names = run_example(example, "docs/PYTHON.md")
    assert names["masses"].shape == (1000, 6, 6)
    assert np.array_equal(names["masses"][0], names["mass"])
    # The PD loop brings θ to within 0.01 rad of its set point in 5 s.
    assert np.all(np.abs(names["held"]["q"][-1, :2] - [0.5, -0.3]) < 0.01)
    assert sorted(path.name for path in pathlib.Path("out").iterdir()) == [
        "results.json",
        "table2.csv",
        "table2.md",
        "table3.csv",
        "table3.md",
    ]
    assert "(5001,) (5001, 6) (5001, 2)" in capsys.readouterr().out


def test_the_readme_sweep_runs():
    (example,) = section_blocks("README.md", "Sweeps", "python")
    names = run_example(example, "README.md")
    settling = names["settling"]
    assert settling.shape == (100, 2) and np.all(np.isfinite(settling))
    # The first run is the paper's 0 g run: its θ2 settling time is Model.simulate's stepinfo
    # through simulate_many's lone run.
    (alone,) = names["flexarm"].simulate_many([{"payload_kg": 0.0}], outputs="metrics")
    assert np.array_equal(settling[0], alone["settling_time_s"])


def test_the_python_sweeps_example_runs(capsys):
    (example,) = section_blocks("docs/PYTHON.md", "Sweeps", "python")
    names = run_example(example, "docs/PYTHON.md")
    results = names["results"]
    assert len(results) == 52
    assert results[25]["settling_time_s"].shape == (2,)
    assert results[50]["residual_start_s"] == 0.01
    error = results[51]
    assert isinstance(error, names["flexarm"].RunError) and error.index == 51
    assert str(error) == "run 52: payload.mass: must be >= 0, got -1"
    printed = capsys.readouterr().out.splitlines()
    assert printed[1:] == ["0.01", "run 52: payload.mass: must be >= 0, got -1"]
