"""``bench perf`` refuses bad options with one line and exit status 2 (the suites themselves are not run here).

It also says so in one line when the speed suite is absent (an installed package), and the
suite's figure is drawn from a results file.
"""

from __future__ import annotations

import json
import sys

import pytest
from conftest import REPO

from spherebench.benchmarks.cli import main


@pytest.mark.parametrize(
    "argv, words",
    [
        (["perf", "--only", "end_to_end,nonsense"], "unknown section(s) nonsense"),
        (["perf", "--alternative-limit", "0"], "--alternative-limit must be > 0"),
    ],
)
def test_bad_options_are_one_line_and_status_2(argv, words, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert words in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "out" / "perf.json").exists()


def test_an_out_folder_that_cannot_exist_is_refused(capsys, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    assert main(["perf", "--only", "ompl", "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and len(err.strip().splitlines()) == 1


def test_without_the_speed_suite_bench_perf_says_where_it_runs(monkeypatch, capsys):
    # An installed package holds no spherebench.benchmarks.perf (it runs from a checkout): bench still
    # builds its parser, and ``bench perf`` answers in one line with status 2.
    for name in [
        n for n in sys.modules if n == "spherebench.benchmarks.perf" or n.startswith("spherebench.benchmarks.perf.")
    ]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "spherebench.benchmarks.perf", None)  # "import spherebench.benchmarks.perf" fails
    assert main(["perf", "--quick", "--out", "anywhere"]) == 2
    err = capsys.readouterr().err
    assert "python -m spherebench.benchmarks.perf" in err and "checkout" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    with pytest.raises(SystemExit) as done:
        main(["--help"])
    assert done.value.code == 0 and "perf" in capsys.readouterr().out


def test_the_figure_is_drawn_from_a_results_file(tmp_path):
    from spherebench.benchmarks.perf.figure import write_perf_plot

    results = json.loads((REPO / "benchmarks" / "perf" / "results" / "perf.json").read_text())
    write_perf_plot(results, tmp_path / "perf.png")
    assert (tmp_path / "perf.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    write_perf_plot({}, tmp_path / "empty.png")  # nothing measured: no figure
    assert not (tmp_path / "empty.png").exists()
