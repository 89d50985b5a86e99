"""The README's Python example works as a user runs it: from their own project folder.

That folder may hold packages of its own named like the repository's folders (``planners``,
``toolkit``, ``benchmarks``): Spherebench imports only ``spherebench``, so theirs never shadow it.
"""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import REPO

# what a user's own packages do when imported: fail loudly, so an import of them by Spherebench shows
SHADOW = 'raise ImportError("the user\'s own {name} package was imported by Spherebench")\n'


def readme_python_example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", (REPO / "README.md").read_text(), flags=re.S)
    assert len(blocks) == 1, "the README has one Python example"
    return blocks[0]


def test_the_readme_example_runs_from_a_project_with_its_own_planners_toolkit_and_benchmarks(tmp_path):
    for name in ("planners", "toolkit", "benchmarks"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "__init__.py").write_text(SHADOW.format(name=name))
    (tmp_path / "example.py").write_text(readme_python_example())
    # run as `python example.py` from the project folder: the folder is first on sys.path
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("Status.EXACT") or done.stdout.startswith("exact"), done.stdout


def test_the_user_packages_would_be_seen_if_imported(tmp_path):
    # the check above can fail: a script that imports the user's `planners` gets their package
    (tmp_path / "planners").mkdir()
    (tmp_path / "planners" / "__init__.py").write_text(SHADOW.format(name="planners"))
    (tmp_path / "example.py").write_text("import planners\n")
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert done.returncode != 0 and "the user's own planners package" in done.stderr
