"""`flexarm.reproduce` writes the files of `flexarm reproduce`: the same tables byte for
byte, the same results.json but for the timings, the same figure files."""

import json
import pathlib

import pytest

import flexarm

TIMINGS = ("wall_time_s", "compute_time_s")


def timeless(results):
    return {key: value for key, value in results.items() if key not in TIMINGS}


@pytest.mark.parametrize("figures", [False, True])
def test_reproduce_writes_the_files_of_the_cli(cli, tmp_path, figures):
    ours, theirs = tmp_path / "python", tmp_path / "cli"
    result = flexarm.reproduce(str(ours), figures=figures)
    cli.stdout("reproduce", "--out", str(theirs), *([] if figures else ["--no-figures"]))

    names = sorted(path.name for path in theirs.iterdir())
    assert sorted(path.name for path in ours.iterdir()) == names
    assert sorted(pathlib.Path(path).name for path in result["files"]) == names
    assert ("fig2.svg" in names) == figures
    assert ("arm_snapshots_as_printed.png" in names) == figures
    for name in ("table2.md", "table2.csv", "table3.md", "table3.csv"):
        assert (ours / name).read_text() == (theirs / name).read_text(), name
    written = json.loads((ours / "results.json").read_text())
    assert timeless(written) == timeless(json.loads((theirs / "results.json").read_text()))
    # The returned results are the file's content, number lists as arrays.
    runs = result["results"]["reproduction"]["presets"][0]["runs"]
    assert len(runs) == len(written["reproduction"]["presets"][0]["runs"])
    for key in TIMINGS:
        assert result["results"][key] == written[key]


def test_reproduce_with_one_mode_per_link_matches_the_cli(cli, tmp_path):
    ours, theirs = tmp_path / "python", tmp_path / "cli"
    flexarm.reproduce(ours, modes_per_link=1, figures=False)
    cli.stdout("reproduce", "--modes", "1", "--out", str(theirs), "--no-figures")
    assert (ours / "table3.csv").read_text() == (theirs / "table3.csv").read_text()


def test_reproduce_errors_name_the_cause(cli, tmp_path):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    with pytest.raises(ValueError) as raised:
        flexarm.reproduce(blocker / "out", figures=False)
    assert str(raised.value) == cli.error("reproduce", "--out", str(blocker / "out"), "--no-figures")
    with pytest.raises(ValueError) as raised:
        flexarm.reproduce(tmp_path / "out", modes_per_link=5)
    expected = cli.error("reproduce", "--modes", "5", "--out", str(tmp_path / "out"))
    assert str(raised.value) == expected


def test_reproduce_of_the_linearised_model_matches_the_cli(cli, tmp_path):
    ours, theirs = tmp_path / "python", tmp_path / "cli"
    flexarm.reproduce(ours, figures=False, model="linearised")
    cli.stdout("reproduce", "--model", "linearised", "--out", str(theirs), "--no-figures")
    assert (ours / "table2.csv").read_text() == (theirs / "table2.csv").read_text()
    assert json.loads((ours / "results.json").read_text())["reproduction"]["model"] == "linearised"


def test_an_unknown_model_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match='model: expected "full" or "linearised", got "affine"'):
        flexarm.reproduce(tmp_path / "out", figures=False, model="affine")
