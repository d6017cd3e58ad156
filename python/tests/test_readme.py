"""The README's Python section: its shell commands are the ones `.ci/run` runs, line for line,
and its example runs and says what it claims."""

import pathlib
import re

import numpy as np

from conftest import REPO_ROOT


def readme_blocks(language):
    """The fenced blocks of `language` in the README's section "From Python"."""
    text = (REPO_ROOT / "README.md").read_text()
    section = text.split("## From Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(rf"```{language}\n(.*?)```", section, flags=re.DOTALL)


def test_the_readme_commands_are_what_ci_runs():
    (commands,) = readme_blocks("sh")
    ci = (REPO_ROOT / ".ci" / "run").read_text().splitlines()
    lines = commands.strip().splitlines()
    start = ci.index(lines[0])
    assert ci[start : start + len(lines)] == lines


def test_the_readme_example_runs(tmp_path, monkeypatch, capsys):
    (example,) = readme_blocks("python")
    monkeypatch.chdir(tmp_path)
    names = {}
    exec(compile(example, "README.md", "exec"), names)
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
