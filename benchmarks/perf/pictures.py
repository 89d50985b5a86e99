"""``python -m spherebench.benchmarks.perf.pictures``: every picture in docs/ and worlds/, made again from the code.

Each picture is made the way its page says it was made, by the ``bench`` command of
today in a fresh process (so a picture can never show an older drawing than the
code's):

* ``worlds/NAME.png``: each bundled world with the paths of ``astar-w1`` and ``astar``
  (``bench run NAME --planners astar-w1,astar --runs 1 --json``, then ``bench export --results``);
* ``docs/families/FAMILY.png``: the world ``bench generate`` draws with the seed and
  parameters docs/families.md gives, drawn alone (``bench export``);
* ``docs/outputs-crowded.png``: ``bench run worlds/crowded.json --runs 5 --time-limit 0.5 --plot``;
* ``docs/sensing-crowded.png``: ``bench run crowded --sensing 2 --planners
  astar,astar-w1,dstarlite,rrtconnect --runs 5 --plot``;
* ``docs/report-crowded.png``: ``bench run worlds/crowded.json --runs 10 --report``, the
  page screenshot in Chromium (Playwright, ``/usr/bin/chromium``; skipped with a note when
  either is missing).

* ``docs/import-torus.png``: docs/import.md's worked example (``bench import``, ``bench run``,
  ``bench export --source-mesh``).

``--only NAME,...`` makes some of them (worlds, families, outputs, sensing, report, import).
Runs from a checkout (benchmarks/perf is not installed); the clock-limited runs make
pictures that differ a little from run to run, as their numbers do.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
BENCH = [sys.executable, "-m", "spherebench.benchmarks"]
# docs/families.md: the command under each family's picture
FAMILY_COMMANDS = {
    "random": ["--seed", "21"],
    "clutter": ["--seed", "21"],
    "narrow": ["--seed", "21", "--param", "clearance=1.5", "--param", "holes=2"],
    "trap": ["--seed", "21"],
    "shell": ["--seed", "21", "--param", "opening=3"],
    "random-box": ["--seed", "21"],
    "clutter-box": ["--seed", "21"],
}
CHROMIUM = "/usr/bin/chromium"


def bench(*args: str, cwd: Path = REPO) -> None:
    print("bench", *args, flush=True)
    subprocess.run([*BENCH, *args], cwd=cwd, check=True, stdout=subprocess.DEVNULL)


def worlds(scratch: Path) -> None:
    for world in sorted((REPO / "worlds").glob("*.json")):
        results = scratch / f"{world.stem}.json"
        bench("run", str(world), "--planners", "astar-w1,astar", "--runs", "1", "--json", str(results), "--quiet")
        bench("export", str(world), "--results", str(results), "--out", str(REPO / "worlds" / f"{world.stem}.png"))


def families(scratch: Path) -> None:
    for family, options in FAMILY_COMMANDS.items():
        folder = scratch / family
        bench("generate", family, *options, "--out", str(folder))
        [world] = sorted(folder.glob("*.json"))
        bench("export", str(world), "--out", str(REPO / "docs" / "families" / f"{family}.png"))


def outputs(scratch: Path) -> None:
    bench(
        "run",
        "worlds/crowded.json",
        "--runs",
        "5",
        "--time-limit",
        "0.5",
        "--plot",
        "docs/outputs-crowded.png",
        "--quiet",
    )


def sensing(scratch: Path) -> None:
    bench(
        "run",
        "crowded",
        "--sensing",
        "2",
        "--planners",
        "astar,astar-w1,dstarlite,rrtconnect",
        "--runs",
        "5",
        "--plot",
        "docs/sensing-crowded.png",
        "--quiet",
    )


def imported(scratch: Path) -> None:
    """docs/import-torus.png: the worked example of docs/import.md, its commands run in the scratch folder."""
    import trimesh  # heavy: only for the example's mesh

    trimesh.creation.torus(major_radius=2, minor_radius=0.5).export(scratch / "torus.obj")
    bench(*IMPORT_EXAMPLE[0], cwd=scratch)
    bench(*IMPORT_EXAMPLE[1], cwd=scratch)
    bench(*IMPORT_EXAMPLE[2], "--out", str(REPO / "docs" / "import-torus.png"), cwd=scratch)


# docs/import.md's example after its first line (which makes torus.obj): import, run, export (without --out)
IMPORT_EXAMPLE = (
    ["import", "torus.obj", "--out", "torus.json", "--start", "2,0,1.2", "--goal", "2,0,-1.2", "--resolution", "0.2",
     "--safety-rim", "0.1", "--margin", "1"],
    ["run", "torus.json", "--planners", "astar,rrtconnect", "--param", "astar.step=0.1", "--runs", "1", "--json",
     "torus-results.json", "--quiet"],
    ["export", "torus.json", "--results", "torus-results.json", "--source-mesh", "torus.obj"],
)  # fmt: skip


def report(scratch: Path) -> None:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        print("note: report-crowded.png not made: Playwright is not installed (pip install -e '.[test]')")
        return
    if not Path(CHROMIUM).exists():
        print(f"note: report-crowded.png not made: no Chromium at {CHROMIUM} (apt-get install chromium)")
        return
    page_file = scratch / "crowded.html"
    # run in the scratch folder with relative names: the page shows its results file's name as given
    crowded = str(REPO / "worlds" / "crowded.json")
    bench("run", crowded, "--runs", "10", "--json", "crowded.json", "--report", "crowded.html", "--quiet", cwd=scratch)
    with sync_playwright() as p:  # as docs/report.md shows it
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.goto(page_file.as_uri())
        page.wait_for_selector("body[data-ready=true]")
        shot = scratch / "report.png"
        page.screenshot(path=str(shot), full_page=True)
        browser.close()
    shutil.copy(shot, REPO / "docs" / "report-crowded.png")
    print("wrote docs/report-crowded.png")


MAKERS = {
    "worlds": worlds,
    "families": families,
    "outputs": outputs,
    "sensing": sensing,
    "report": report,
    "import": imported,
}


def targets() -> dict[str, list[Path]]:
    """The pictures each maker writes (tests/test_docs.py checks that they are all the pictures there are)."""
    return {
        "worlds": [REPO / "worlds" / f"{w.stem}.png" for w in sorted((REPO / "worlds").glob("*.json"))],
        "families": [REPO / "docs" / "families" / f"{family}.png" for family in FAMILY_COMMANDS],
        "outputs": [REPO / "docs" / "outputs-crowded.png"],
        "sensing": [REPO / "docs" / "sensing-crowded.png"],
        "report": [REPO / "docs" / "report-crowded.png"],
        "import": [REPO / "docs" / "import-torus.png"],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m spherebench.benchmarks.perf.pictures", description=__doc__)
    parser.add_argument("--only", default=",".join(MAKERS), help=f"comma-separated, of {', '.join(MAKERS)}")
    args = parser.parse_args(argv)
    chosen = [name.strip() for name in args.only.split(",") if name.strip()]
    unknown = [name for name in chosen if name not in MAKERS]
    if unknown:
        parser.error(f"--only: unknown {', '.join(unknown)}; choose from {', '.join(MAKERS)}")
    with tempfile.TemporaryDirectory() as scratch:
        for name in chosen:
            MAKERS[name](Path(scratch))
    return 0


if __name__ == "__main__":
    sys.exit(main())
