"""Docs that cannot drift: every list the code knows is generated into docs/ or checked against it here."""

import json
import re
import subprocess
import sys

import pytest
from conftest import REPO
from test_cli import bench

from spherebench.benchmarks.cli import COMMANDS, EXIT_STATUSES, build_parser
from spherebench.benchmarks.results.write import CSV_FIELDS
from spherebench.benchmarks.worlds.families import FAMILIES
from spherebench.planner import make_planner, planner_names
from spherebench.world import (
    BOUNDARY_KEYS,
    GENERATOR_KEYS,
    GENERATOR_OPTIONAL_KEYS,
    OBSTACLE_KEYS,
    REFERENCE_KEYS,
    SOURCE_KEYS,
    TOP_LEVEL_KEYS,
)

DOCS = REPO / "docs"
# the page that documents each bench subcommand and its options
PAGES = {
    "run": "running.md",
    "planners": "planners.md",
    "worlds": "world-format.md",
    "generate": "families.md",
    "reference": "smoothing.md",
    "paper": "paper.md",
    "report": "statistics.md",
    "export": "outputs.md",
    "plot": "outputs.md",
    "import": "import.md",
    "perf": "performance.md",
}
ALL_DOCS = sorted(DOCS.glob("*.md")) + [REPO / "README.md", REPO / "worlds" / "README.md", REPO / "CONTRIBUTING.md"]


def page(name: str) -> str:
    return (DOCS / name).read_text(encoding="utf-8")


def mentions(text: str, word: str) -> bool:
    """``word`` as a whole token (not the start of a longer name: `--json` is not `--json-x`)."""
    return re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", text) is not None


def test_the_generated_blocks_are_up_to_date():
    done = subprocess.run(
        [sys.executable, "-m", "spherebench.benchmarks.perf.doclists", "--check"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr


def test_the_check_notices_a_stale_block(tmp_path):
    from spherebench.benchmarks.perf import doclists

    for relative in {p for p, _ in doclists.BLOCKS.values()}:
        (tmp_path / relative).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / relative).write_text((REPO / relative).read_text().replace("| `step` |", "| `stride` |"))
    stale = [p for p, (old, new) in doclists.regenerate(tmp_path).items() if old != new]
    assert stale == [tmp_path / "docs" / "planners.md"]


def test_every_planner_and_parameter_is_in_planners_md():
    text = page("planners.md")
    overview = text[: text.index("## Setting parameters")]
    for name in planner_names():
        assert f"| `{name}` |" in overview, name
        section = text[text.index(f"### `{name}`") :]
        for spec in make_planner(name).PARAMS:
            assert f"| `{spec.name}` |" in section.split("\n### ")[0], (name, spec.name)


# "...; allowed keys are a, b" and the like, in any page: the lists of now
def quoted_lists(pattern: str):
    for path in ALL_DOCS:
        for match in re.finditer(pattern, path.read_text(encoding="utf-8")):
            yield path.name, [word.strip() for word in match.group(1).split(",")]


def test_key_and_planner_lists_in_messages_are_the_codes():
    generator = GENERATOR_KEYS + GENERATOR_OPTIONAL_KEYS  # the keys a generator record allows
    keys = [list(k) for k in (TOP_LEVEL_KEYS, BOUNDARY_KEYS, OBSTACLE_KEYS, generator, REFERENCE_KEYS)]
    found = list(quoted_lists(r"allowed keys are ([\w, ]+)"))
    assert found
    for where, listed in found:
        assert listed in keys, (where, listed)
    found = list(quoted_lists(r"known planners: ([\w, -]+?)(?:, or all)?[`\n]"))
    assert found
    for where, listed in found:
        assert listed == planner_names(), (where, listed)


def test_parameter_lists_in_messages_are_the_codes():
    found = []
    for path in ALL_DOCS:
        for match in re.finditer(
            r"([\w-]+): unknown parameter '\w+'(?: \(did you mean [^)]*\))?; its parameters are ([\w, ]+)",
            path.read_text(encoding="utf-8"),
        ):
            owner, listed = match.group(1), [w.strip() for w in match.group(2).split(",")]
            if owner in FAMILIES:  # bench generate's families have parameters too
                assert listed == [p.name for p in FAMILIES[owner].params], (path.name, owner, listed)
            else:
                assert listed == [s.name for s in make_planner(owner).PARAMS], (path.name, owner, listed)
            found.append(listed)
    assert found


def test_bundled_and_family_lists_in_messages_are_the_codes():
    from spherebench.world import bundled_worlds

    found = list(quoted_lists(r"\(bundled: ([\w, ]+)\)"))
    assert found
    for where, listed in found:
        assert listed == list(bundled_worlds()), where
    for where, listed in quoted_lists(r"the families are ([\w, -]+)"):
        assert listed == list(FAMILIES), where


def test_every_world_key_is_in_the_key_table():
    text = page("world-format.md")
    table = text[text.index("## Keys") : text.index("## The validity rule")]
    rows = re.findall(r"^\| `([^`]+)` \|", table, re.M)
    expected = (
        list(TOP_LEVEL_KEYS)
        + [f"boundary.{k}" for k in BOUNDARY_KEYS]
        + [f"obstacles[k].{k}" for k in OBSTACLE_KEYS]
        + [f"generator.{k}" for k in GENERATOR_KEYS + GENERATOR_OPTIONAL_KEYS]
        + [f"reference.{k}" for k in REFERENCE_KEYS]
        + [f"source.{k}" for k in SOURCE_KEYS]
    )
    assert sorted(rows) == sorted(expected)


@pytest.fixture(scope="module")
def results_documents(tmp_path_factory):
    folder = tmp_path_factory.mktemp("docs")
    documents = []
    for extra in (["--simplify"], ["--sensing", "2"]):
        out = folder / f"r{len(documents)}.json"
        done = bench(
            "run",
            "single",
            "--planners",
            "astar,rrtstar",
            "--runs",
            "1",
            "--time-limit",
            "0.2",
            "--json",
            str(out),
            "--quiet",
            *extra,
        )
        assert done.returncode == 0, done.stderr
        documents.append(json.loads(out.read_text()))
    return documents


def test_every_record_field_and_setting_is_in_results_format_md(results_documents):
    text = page("results-format.md")
    for document in results_documents:
        names = set(document) | set(document["settings"]) | set(document["environment"])
        names |= {f"worlds[].{k}" for entry in document["worlds"] for k in entry}
        for record in document["runs"]:
            names |= set(record)
        for name in sorted(names):
            assert f"`{name}`" in text, name


def test_the_csv_columns_are_the_codes():
    text = page("results-format.md")
    block = text[text.index("<!-- generated: csv-columns") :]
    assert ",".join(CSV_FIELDS) in block.split("<!-- end generated")[0]
    # the sample row has one cell per column
    sample = re.search(r"A real row:\n\n```\n(.*)\n```", text).group(1)
    import csv

    assert len(next(csv.reader([sample]))) == len(CSV_FIELDS)


def test_the_exit_statuses_are_the_codes():
    text = page("running.md")
    table = text[text.index("## Exit statuses") :]
    assert [int(s) for s in re.findall(r"^\| (\d+) \|", table, re.M)] == list(EXIT_STATUSES)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_subcommand_and_option_is_documented(command):
    parser = build_parser()
    text = page(PAGES[command])
    assert f"bench {command}" in text
    sub = parser.commands[command]
    for action in sub._actions:
        for option in action.option_strings:
            if option.startswith("--") and option != "--help":
                assert mentions(text, option), (command, option, PAGES[command])
    assert all(
        f"bench {c}" in (REPO / "README.md").read_text() + "".join(p.read_text() for p in ALL_DOCS) for c in COMMANDS
    )


def test_no_help_text_holds_a_literal_percent_escape():
    parser = build_parser()
    helps = {"bench": parser.format_help()} | {name: sub.format_help() for name, sub in parser.commands.items()}
    for name, text in helps.items():
        assert "%%" not in text, name
        assert "%(" not in text, name  # an argparse placeholder left unexpanded


def test_every_picture_in_docs_and_worlds_is_made_by_the_pictures_script():
    from spherebench.benchmarks.perf import pictures

    made = sorted(path for paths in pictures.targets().values() for path in paths)
    there = sorted([*DOCS.rglob("*.png"), *(REPO / "worlds").glob("*.png")])
    assert made == there
    assert set(pictures.targets()) == set(pictures.MAKERS)
    # and CONTRIBUTING says how to run it
    assert "python -m spherebench.benchmarks.perf.pictures" in (REPO / "CONTRIBUTING.md").read_text()
