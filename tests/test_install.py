"""setup.py never installs an earlier build's core: SPHEREBENCH_PURE_PYTHON=1 builds none, a failed build leaves none.

pip builds a wheel from a copy of the sources whose build/ folder holds a planted "earlier core",
newer than every source, so that setuptools on its own would count it as up to date and ship it.
"""

import os
import shutil
import subprocess
import sys
import sysconfig
import time
import zipfile

from conftest import REPO

SOURCES = (
    "setup.py",
    "pyproject.toml",
    "MANIFEST.in",
    "README.md",
    "LICENSE",
    "toolkit",
    "planners",
    "benchmarks",
    "csrc",
    "worlds",
)


def wheel_files(tmp_path, **env) -> tuple[list[str], str]:
    tree = tmp_path / "src"
    for name in SOURCES:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, tree / name, symlinks=True, ignore=shutil.ignore_patterns("_core*", "results"))
        else:
            tree.mkdir(exist_ok=True)
            shutil.copy(source, tree / name)
    lib = tree / "build" / f"lib.{sysconfig.get_platform()}-cpython-{sys.version_info.major}{sys.version_info.minor}"
    stale = lib / "spherebench" / f"_core{sysconfig.get_config_var('EXT_SUFFIX')}"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"an earlier build")
    future = time.time() + 3600
    os.utime(stale, (future, future))
    done = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-v", "--no-deps", "-w", str(tmp_path / "wheel"), str(tree)],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    [wheel] = (tmp_path / "wheel").glob("*.whl")
    return zipfile.ZipFile(wheel).namelist(), done.stdout + done.stderr


def test_pure_python_install_builds_no_core_whatever_the_build_folder_holds(tmp_path):
    files, log = wheel_files(tmp_path, SPHEREBENCH_PURE_PYTHON="1")
    assert "spherebench/world.py" in files
    assert [f for f in files if "_core" in f] == []
    assert "no compiled core is built" in log


def test_a_failed_compilation_leaves_no_earlier_core(tmp_path):
    files, log = wheel_files(tmp_path, CC="/bin/false", SPHEREBENCH_PURE_PYTHON="0")
    assert [f for f in files if "_core" in f] == []
    assert "removing the earlier build's" in log
