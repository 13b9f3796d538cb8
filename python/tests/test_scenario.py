"""pathtrack.load, Scenario.from_str and ScenarioError."""

import pytest

import pathtrack
from conftest import PAPER, REPO, SCENARIOS


def test_load_reads_the_scenario():
    s = pathtrack.load(PAPER)
    assert s.name == "paper_friction"
    assert s.controllers == ["arai-tachi", "computed-torque", "time-scaling"]
    assert s.controller_kinds[0] == ("arai-tachi", "arai-tachi")
    assert s.control_period == 0.001
    assert s.file == str(PAPER)
    assert s.text == PAPER.read_text()
    assert pathtrack.Scenario.load(str(PAPER)).name == "paper_friction"


def test_from_str_resolves_paths_against_base_dir(tmp_path):
    s = pathtrack.Scenario.from_str(PAPER.read_text(), SCENARIOS)
    assert s.name == "paper_friction"
    assert s.file == str(SCENARIOS / "<string>")
    named = pathtrack.Scenario.from_str(PAPER.read_text(), SCENARIOS, file="mine.toml")
    assert named.file == "mine.toml"
    # The URDF is relative to base_dir: from another folder it is not found.
    with pytest.raises(pathtrack.ScenarioError, match="robot.urdf") as e:
        pathtrack.Scenario.from_str(PAPER.read_text(), tmp_path / "a")
    assert str(e.value).startswith(str(tmp_path / "a" / "<string>") + ": robot.urdf: ")


def bad_scenario(tmp_path, old, new):
    text = PAPER.read_text()
    assert old in text
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new).replace('"../models/', f'"{REPO}/models/'))
    return p


def test_bad_value_names_the_key_like_the_cli(tmp_path, cli):
    p = bad_scenario(tmp_path, "radius = 0.1 ", "radius = -0.1 ")
    with pytest.raises(pathtrack.ScenarioError) as e:
        pathtrack.load(p)
    msg = str(e.value)
    assert "path.radius" in msg and str(p) in msg
    assert "\n" not in msg
    out = cli("run", "--no-record", p, check=False)
    assert out.returncode == 2
    assert out.stderr.strip() == f"error: {msg}"


def test_syntax_error_names_the_line(tmp_path, cli):
    p = bad_scenario(tmp_path, "laps = 1", "laps = = 1")
    with pytest.raises(pathtrack.ScenarioError, match=r"line \d+") as e:
        pathtrack.load(p)
    out = cli("run", "--no-record", p, check=False)
    assert out.stderr.strip() == f"error: {e.value}"


def test_missing_file():
    with pytest.raises(pathtrack.ScenarioError, match="no_such.toml"):
        pathtrack.load("no_such.toml")


def test_scenario_error_is_a_value_error():
    assert issubclass(pathtrack.ScenarioError, ValueError)


def test_wrong_argument_type():
    with pytest.raises(TypeError, match="Scenario or a path"):
        pathtrack.plan(42)
