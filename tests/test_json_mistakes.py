"""A world file that is not JSON: the line and column of the mistake itself, its cause, the line and a caret.

Each case writes a valid world with one slip, and knows by hand where the slip is (the position
in the text that the message must point at), independently of how the explanation finds it.
"""

import json

import pytest
from conftest import REPO, refusal

from spherebench.errors import UsageError, WorldError
from spherebench.world import load_world

GOOD = """{
  "name": "mine",
  "boundary": {"center": [0, 0, 0], "radius": 10},
  "safety_rim": 0.3,
  "start": [-5, 0, 0],
  "goal": [5, 0, 0],
  "obstacles": [
    {"center": [0, 0, 0], "radius": 2, "name": "pillar"},
    {"center": [0, 4, 0], "radius": 1}
  ]
}
"""


def slip(old: str, new: str, at: str) -> tuple[str, int]:
    """GOOD with ``old`` replaced by ``new``, and the index in the new text of ``at`` (which ends in the slip)."""
    assert GOOD.count(old) == 1
    text = GOOD.replace(old, new)
    assert text.count(at) == 1, at
    return text, text.index(at) + len(at)


def line_column(text: str, index: int) -> tuple[int, int]:
    before = text[:index]
    return before.count("\n") + 1, len(before) - (before.rfind("\n") + 1) + 1


# name: (text, index of the mistake, words of the cause)
CASES = {
    # the mistake is the end of the value before the missing comma, not the next line
    "missing comma": (*slip('"safety_rim": 0.3,', '"safety_rim": 0.3', '"safety_rim": 0.3'), "comma is missing"),
    "missing comma between obstacles": (
        *slip('"name": "pillar"},', '"name": "pillar"}', '"name": "pillar"}'),
        "comma is missing",
    ),
    # the mistake is the comma itself
    "trailing comma in a list": (*slip('"radius": 1}\n', '"radius": 1},\n', '"radius": 1}'), "trailing comma"),
    "trailing comma in an object": (
        *slip('"radius": 10}', '"radius": 10,}', '"radius": 10'),
        "trailing comma",
    ),
    "comment after a value": (
        *slip('"safety_rim": 0.3,', '"safety_rim": 0.3, // the paper\'s rim', '"safety_rim": 0.3, '),
        "a comment",
    ),
    "comment line": (*slip('  "safety_rim"', '  /* rim */\n  "safety_rim"', '"radius": 10},\n  '), "a comment"),
    "single quotes": (*slip('"name": "mine"', "'name': 'mine'", "{\n  "), "single quotes"),
    "unquoted key": (
        *slip('"safety_rim"', "safety_rim", '"boundary": {"center": [0, 0, 0], "radius": 10},\n  '),
        "unquoted key",
    ),
    "NaN": (*slip('"safety_rim": 0.3', '"safety_rim": NaN', '"safety_rim": '), "NaN is not a number"),
    "Infinity": (
        *slip('"radius": 10}', '"radius": -Infinity}', '"boundary": {"center": [0, 0, 0], "radius": '),
        "-Infinity is not a number",
    ),
    "Python's True": (*slip('"safety_rim": 0.3', '"safety_rim": True', '"safety_rim": '), "JSON writes true"),
    "missing colon": (*slip('"safety_rim": 0.3', '"safety_rim" 0.3', '"safety_rim"'), "colon is missing"),
    "backslash": (*slip('"name": "mine"', '"name": "C:\\\\worlds"'.replace("\\\\", "\\"), '"name": "C:'), "backslash"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_mistake_itself_is_named_with_line_column_and_cause(tmp_path, name):
    text, index, cause = CASES[name]
    path = tmp_path / "w.json"
    path.write_text(text)
    with pytest.raises(WorldError) as caught:
        load_world(path)
    line, column = line_column(text, index)
    message = str(caught.value)
    assert message.startswith(f"{path}: line {line}, column {column}: not valid JSON: "), (message, line, column)
    assert cause in message and "\n" not in message
    source, caret, hint = caught.value.detail
    assert source.split(" | ", 1)[1] == text.splitlines()[line - 1]
    # the caret stands under the column named
    assert caret.index("^") - caret.index("|") - 2 == column - 1
    assert hint.startswith("hint: ") and all(w in hint for w in ("comma", "comment", "single quotes", "NaN"))


def test_a_file_cut_short_points_at_its_end(tmp_path):
    path = tmp_path / "w.json"
    text = GOOD[: GOOD.index('"radius": 1}') + len('"radius": 1}')] + "\n"
    path.write_text(text)
    line, column = line_column(text, len(text) - 1)
    with pytest.raises(WorldError, match=f"line {line}, column {column}: not valid JSON: the file ends too soon"):
        load_world(path)
    path.write_text(GOOD[: GOOD.index("pillar")])  # cut inside a string
    with pytest.raises(WorldError, match="closing double quote is missing"):
        load_world(path)


def test_a_long_line_is_shown_around_the_mistake(tmp_path):
    text = json.dumps(json.loads((REPO / "worlds" / "crowded.json").read_text()))  # the world on one line
    assert text.count(', "goal_tolerance"') == 1
    broken = text.replace(', "goal_tolerance"', ' "goal_tolerance"')
    path = tmp_path / "w.json"
    path.write_text(broken)
    with pytest.raises(WorldError) as caught:
        load_world(path)
    source, caret, _ = caught.value.detail
    assert len(source) < 120 and "..." in source
    shown = source.split(" | ", 1)[1]
    # just before the caret: the end of the value before the missing comma
    at = caret.index("^") - caret.index("|") - 2
    assert shown[at:].lstrip().startswith('"goal_tolerance"')


def test_control_characters_of_the_line_do_not_reach_the_terminal(tmp_path):
    path = tmp_path / "w.json"
    path.write_text('{"name": "x\x1b[2J", \x1b[31m}')
    with pytest.raises(WorldError) as caught:
        load_world(path)
    assert "\x1b" not in "".join(caught.value.detail)


def test_results_files_are_explained_too(tmp_path):
    from spherebench.benchmarks.results.load import load_results

    path = tmp_path / "r.json"
    path.write_text('{"format": "spherebench-results/1",\n "runs": [],\n}\n')
    with pytest.raises(UsageError) as caught:
        load_results(path)
    assert str(caught.value).startswith(f"{path}: line 2, column 12: not valid JSON: a trailing comma")


def test_bench_prints_the_line_the_caret_and_the_hint_exit_2(tmp_path):
    from test_cli import bench

    text, index, _ = CASES["missing comma"]
    path = tmp_path / "w.json"
    path.write_text(text)
    done = bench("run", str(path), "--runs", "1")
    assert done.returncode == 2 and done.stdout == ""
    line = refusal(done.stderr)
    assert line == f"WorldError: {path}: line 4, column 20: not valid JSON: a comma is missing after this value"
    assert done.stderr.splitlines()[1:3] == ['    4 |   "safety_rim": 0.3', "      |                    ^"]
