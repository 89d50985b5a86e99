"""``bench perf`` refuses bad options with one line and exit status 2 (the suites themselves are not run here)."""

from __future__ import annotations

import pytest

from benchmarks.cli import main


@pytest.mark.parametrize("argv, words", [
    (["perf", "--only", "end_to_end,nonsense"], "unknown section(s) nonsense"),
    (["perf", "--alternative-limit", "0"], "--alternative-limit must be > 0"),
])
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
