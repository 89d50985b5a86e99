"""spherebench.benchmarks.present.progress: drawn on a terminal only, names the run in progress, erases itself."""

from __future__ import annotations

import io
import time

from spherebench.benchmarks.cli import main
from spherebench.benchmarks.present.progress import ProgressBar, progress_line, wanted


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


ORDER = [("single", "astar"), ("single", "rrtstar"), ("multi", "astar")]


def test_line_shows_done_total_world_and_planner():
    assert (
        progress_line(1, 3, "single", "rrtstar", 2.4)
        == "[######..............]  1/3 runs  single  rrtstar  2s, 5s left"
    )
    assert progress_line(3, 3, None, None, 9.6) == "[####################]  3/3 runs  10s"  # nothing left to estimate
    assert progress_line(0, 3, "single", "astar", 0.4, world_number=1, worlds=2) == (
        "[....................]  0/3 runs  world 1/2 single  astar  0s"
    )
    assert len(progress_line(1, 3, "a" * 200, "astar", 0, width=40)) == 39  # never wraps the terminal


def test_only_a_terminal_gets_a_bar_and_quiet_turns_it_off():
    assert wanted(Terminal(), quiet=False)
    assert not wanted(Terminal(), quiet=True)
    assert not wanted(io.StringIO(), quiet=False)  # a pipe or a log file


def test_bar_names_the_next_run_and_is_erased_at_the_end():
    screen = Terminal()
    with ProgressBar(ORDER, stream=screen, delay_s=0.0) as bar:
        bar.update({}, 1, 3)
        assert screen.getvalue().endswith(
            "\r[" + "#" * 6 + "." * 14 + "]  1/3 runs  world 1/2 single  rrtstar  0s, 0s left\033[K"
        )
        bar.update({}, 2, 3)
        assert "2/3 runs  world 2/2 multi  astar" in screen.getvalue()
    assert screen.getvalue().endswith("\r\033[K")


def test_quick_benchmarks_never_draw():
    screen = Terminal()
    with ProgressBar(ORDER, stream=screen, delay_s=60.0) as bar:
        for done in (1, 2, 3):
            bar.update({}, done, 3)
    assert screen.getvalue() == ""


def test_first_draw_does_not_wait_for_the_first_run_to_finish():
    screen = Terminal()
    with ProgressBar(ORDER, stream=screen, delay_s=0.05):
        deadline = time.monotonic() + 10
        while "0/3 runs  world 1/2 single  astar" not in screen.getvalue() and time.monotonic() < deadline:
            time.sleep(0.01)
    assert "0/3 runs  world 1/2 single  astar" in screen.getvalue()


def test_bench_run_with_stderr_not_a_terminal_prints_no_bar(capsys):
    from pathlib import Path

    world = str(Path(__file__).resolve().parents[1] / "worlds" / "single.json")
    assert main(["run", world, "--planners", "astar", "--runs", "2"]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err and "runs" not in err


def test_bench_run_takes_a_folder_of_worlds_in_name_order(tmp_path):
    import json
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    worlds = Path(__file__).resolve().parents[1] / "worlds"
    folder = tmp_path / "family"
    folder.mkdir()
    for name in ("single", "multi"):
        shutil.copy(worlds / f"{name}.json", folder / f"{name}.json")
    (folder / "notes.txt").write_text("not a world")
    out = tmp_path / "r.json"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "spherebench.benchmarks",
            "run",
            str(folder),
            str(worlds / "crowded.json"),
            "--planners",
            "astar",
            "--runs",
            "1",
            "--json",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert [w["name"] for w in json.loads(out.read_text())["worlds"]] == ["multi", "single", "crowded"]
    empty = tmp_path / "empty"
    empty.mkdir()
    done = subprocess.run(
        [sys.executable, "-m", "spherebench.benchmarks", "run", str(empty)], capture_output=True, text=True
    )
    assert done.returncode == 2 and done.stderr.strip().endswith("empty: a folder with no world files (*.json) in it")
