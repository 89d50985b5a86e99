"""bench run on Dask's distributed scheduler: a real scheduler and real workers on 127.0.0.1.

The module starts ``dask scheduler`` and two ``dask worker`` processes (plain
``dask worker``, so each runs its tasks in a daemonic process under a nanny),
runs benchmarks through them and compares with local runs; it kills a worker
with SIGKILL in the middle of a benchmark, interrupts one with Ctrl-C and
resumes it, and checks every refusal (a worker with another Spherebench, an
unreachable scheduler, a malformed address, a cluster without workers).
Without Dask installed the module skips; under CI=true it fails instead
(.ci/run installs the ``dask`` extra).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import REPO, WORLDS, bench, installed_copy

if os.environ.get("CI", "").lower() == "true":
    import distributed  # noqa: F401  (CI installs the dask extra: missing there is a broken set-up, not a skip)
else:
    pytest.importorskip("distributed", reason="the dask extra is not installed: python -m pip install -e '.[dask]'")

import faulty_planners  # noqa: E402
from distributed import Client  # noqa: E402

from spherebench.benchmarks import cli  # noqa: E402
from spherebench.benchmarks.running.cluster import connect  # noqa: E402
from spherebench.benchmarks.running.cluster.protocol import MAX_BATCH_RUNS, make_batches, parse_scheduler  # noqa: E402
from spherebench.benchmarks.running.runner import run_benchmark  # noqa: E402
from spherebench.benchmarks.running.specs import RunSpec, WorldEntry  # noqa: E402
from spherebench.errors import UsageError  # noqa: E402
from spherebench.planner import Budget, register  # noqa: E402
from spherebench.world import load_world  # noqa: E402

TESTS = Path(__file__).resolve().parent
# the planners that give the same path for the same seed, and two anytime ones under --iterations
REPRODUCIBLE = ["astar", "astar-w1", "rrtconnect", "kpiece1", "rrtstar", "bitstar"]
SAME = ("status", "solved", "path", "path_length", "min_clearance", "expanded", "graph_states", "collision_checks")
SAME += ("waypoints", "first_solution_cost", "seed", "params", "stopped_by")
START_TIMEOUT_S = 90


# --------------------------------------------------------------------------- processes


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class Processes:
    """Subprocesses of one test module, all ended in the fixture's finaliser."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.started: list[subprocess.Popen] = []

    def start(self, *args: str, env: dict | None = None, name: str) -> subprocess.Popen:
        log = open(self.folder / f"{name}.log", "wb")
        process = subprocess.Popen(
            [sys.executable, "-m", "dask", *args],
            cwd=self.folder,
            env={**os.environ, **(env or {})},
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # a Ctrl-C test's signal never reaches them
        )
        log.close()
        self.started.append(process)
        return process

    def scheduler(self, name: str) -> str:
        port = free_port()
        self.start("scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard", name=name)
        address = f"tcp://127.0.0.1:{port}"
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                return address
            except OSError:
                time.sleep(0.1)
        raise RuntimeError(f"the scheduler did not start: {(self.folder / f'{name}.log').read_text()}")

    def worker(self, address: str, name: str, env: dict | None = None) -> subprocess.Popen:
        return self.start(
            "worker", address, "--nworkers", "1", "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
            env=env, name=name,
        )  # fmt: skip

    def stop(self) -> None:
        for process in self.started:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        deadline = time.monotonic() + 10
        for process in self.started:
            try:
                process.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()


def wait_for_workers(address: str, count: int) -> None:
    with Client(address, timeout=START_TIMEOUT_S, set_as_default=False) as client:
        client.wait_for_workers(count, timeout=START_TIMEOUT_S)


@pytest.fixture(scope="module")
def processes(tmp_path_factory):
    started = Processes(tmp_path_factory.mktemp("dask"))
    try:
        yield started
    finally:
        started.stop()


@pytest.fixture(scope="module")
def scheduler(processes):
    """A scheduler and two plain ``dask worker`` processes (nanny, daemonic worker processes) on 127.0.0.1."""
    address = processes.scheduler("scheduler")
    # the worker processes can import the misbehaving planners of tests/faulty_planners.py
    env = {"PYTHONPATH": os.pathsep.join(filter(None, [str(TESTS), os.environ.get("PYTHONPATH")]))}
    for n in range(2):
        processes.worker(address, f"worker-{n}", env=env)
    wait_for_workers(address, 2)
    return address


@pytest.fixture
def session(scheduler):
    wait_for_workers(scheduler, 2)  # a worker killed by an earlier test is back (its nanny restarts it)
    with connect(scheduler) as opened:
        yield opened


def crowded() -> list[WorldEntry]:
    return [WorldEntry(load_world(WORLDS / "crowded.json"), str(WORLDS / "crowded.json"))]


def bench_status(*args: str) -> tuple[int, str, str]:
    """``bench ARGS`` as a subprocess: its exit status, stdout and stderr."""
    done = bench(*args)
    return done.returncode, done.stdout, done.stderr


def bench_here(capsys, *args: str) -> tuple[int, str, str]:
    """``bench ARGS`` in this process (quick: for refusals)."""
    status = cli.main(list(args))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# --------------------------------------------------------------------------- no cluster needed


@pytest.mark.parametrize(
    "text",
    ["tcp://127.0.0.1", "127.0.0.1:8786", "http://127.0.0.1:8786", "tcp://:8786", "tcp://host:port", "local:x", "x"],
)
def test_a_malformed_address_is_one_line_before_anything(capsys, tmp_path, text):
    out = tmp_path / "out.json"
    status, stdout, stderr = bench_here(capsys, "run", "crowded", "--scheduler", text, "--json", str(out))
    assert status == 2 and stdout == ""
    assert stderr.count("\n") == 1 and stderr.startswith(f"UsageError: --scheduler {text}: expected tcp://HOST:PORT")
    assert list(tmp_path.iterdir()) == []


def test_bad_numbers_are_refused():
    for text, words in [("local:0", "N >= 1"), ("tcp://127.0.0.1:0", "port 0"), ("tcp://127.0.0.1:70000", "65535")]:
        with pytest.raises(UsageError, match=words):
            parse_scheduler(text)
    assert parse_scheduler("tcp://[::1]:8786").host == "::1"


def test_an_unreachable_scheduler_is_one_line_and_no_file(capsys, tmp_path):
    out, csv = tmp_path / "out.json", tmp_path / "out.csv"
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    status, stdout, stderr = bench_here(
        capsys, "run", "crowded", "--scheduler", address, "--json", str(out), "--csv", str(csv)
    )
    assert (status, stdout) == (2, "")
    assert stderr == f"UsageError: --scheduler {address}: connection refused (no Dask scheduler listens there)\n"
    assert list(tmp_path.iterdir()) == []


def test_jobs_and_a_scheduler_together_are_refused(capsys):
    status, _, stderr = bench_here(capsys, "run", "crowded", "--scheduler", "local:1", "--jobs", "2")
    assert status == 2 and stderr.startswith("UsageError: --jobs: not with --scheduler")


def test_without_dask_the_option_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(
        sys.modules, "spherebench.benchmarks.running.cluster.client", None
    )  # as if distributed were missing
    with pytest.raises(UsageError, match=r"needs Dask's distributed scheduler .*spherebench\[dask\]"):
        connect("tcp://127.0.0.1:8786")


def test_batches_cover_every_run_once_in_plan_order():
    world = load_world(WORLDS / "crowded.json")
    specs = [RunSpec(WorldEntry(world), planner, {}, r, r) for planner in ("astar", "rrtstar") for r in range(100)]
    for budget, threads in [(Budget(1.0), 1), (Budget(0.1), 2), (Budget(1.0, iterations=100), 8), (Budget(5.0), 64)]:
        batches = make_batches(specs, budget, threads)
        assert [i for batch in batches for i in batch] == list(range(len(specs)))
        assert max(len(b) for b in batches) <= MAX_BATCH_RUNS
        assert len(batches) >= min(len(specs), threads)  # every worker thread gets work
    # anytime planners under the clock use all of it: one run a batch at 1 s
    assert all(len(b) == 1 for b in make_batches(specs, Budget(1.0), 2) if specs[b[0]].planner == "rrtstar")


class Repeating:
    """A dispatcher that answers every run twice, in reverse order, as a rescheduled batch could."""

    def dispatch(self, specs, budget):
        from spherebench.planner import PlanResult, Status

        for index in reversed(range(len(specs))):
            for copy in range(2):
                yield index, PlanResult(Status.TIMEOUT, message=f"copy {copy}"), f"host-{copy}"


def test_each_run_is_recorded_once_whatever_comes_back():
    calls = []
    result = run_benchmark(
        crowded(), ["astar"], runs=3, cluster=Repeating(), on_record=lambda r, done, total: calls.append(done)
    )
    assert [(r["run"], r["status"], r["message"], r["host"]) for r in result.records] == [
        (run, "timeout", "copy 0", "host-0") for run in range(3)
    ]
    assert calls == [1, 2, 3] and result.not_run == 0


def test_a_batch_lost_with_its_workers_stops_the_benchmark_and_is_no_planner_error():
    from types import SimpleNamespace

    from distributed.scheduler import KilledWorker
    from distributed.utils import CancelledError

    from spherebench.benchmarks.running.cluster.client import ClusterSession
    from spherebench.errors import InfrastructureError

    class Lost:
        def __init__(self, error):
            self.error = error

        def result(self):
            raise self.error

    state = SimpleNamespace(batches=0, batch_s=0.0, workers={}, address=parse_scheduler("tcp://127.0.0.1:9"))
    killed = KilledWorker("spherebench-batch-x", SimpleNamespace(address="tcp://127.0.0.1:1"), 3)
    with pytest.raises(InfrastructureError, match="every Dask worker that ran a batch died .4 of them, the last tcp"):
        list(ClusterSession._outcome(state, Lost(killed), [4, 5]))
    with pytest.raises(InfrastructureError, match="cancelled a batch .CancelledError: scheduler-connection-lost"):
        list(ClusterSession._outcome(state, Lost(CancelledError("scheduler-connection-lost")), [4]))
    with pytest.raises(InfrastructureError, match="could not run a batch .ZeroDivisionError"):
        list(ClusterSession._outcome(state, Lost(ZeroDivisionError("a bug")), [4]))


def test_a_runner_that_cannot_start_on_a_dask_worker_stops_the_benchmark(processes, tmp_path):
    # the worker's Python path holds a sitecustomize that ends any runner process at once
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(
        "import os, sys\nif 'spherebench.benchmarks.running.cluster.helper' in sys.orig_argv:\n    os._exit(3)\n"
    )
    address = processes.scheduler("runnerless-scheduler")
    processes.worker(address, "runnerless-worker", env={"PYTHONPATH": str(site)})
    wait_for_workers(address, 1)
    out = tmp_path / "out.json"
    status, stdout, stderr = bench_status(
        "run", "crowded", "--planners", "astar", "--runs", "2", "--json", str(out), "--scheduler", address, "--quiet"
    )
    errors = [line for line in stderr.splitlines() if not line.startswith("note:")]
    assert status == 1 and len(errors) == 1, stderr
    assert errors[0].startswith("WorkerStartError: ") and "exited with code 3 before it could plan" in errors[0]
    assert not out.exists()


def test_a_scheduler_killed_mid_run_stops_the_benchmark_and_resume_runs_the_rest(processes, tmp_path):
    address = processes.scheduler("doomed-scheduler")
    processes.worker(address, "doomed-worker")
    wait_for_workers(address, 1)
    out = tmp_path / "out.json"
    args = ["run", str(WORLDS / "crowded.json"), "--planners", "rrtstar", "--runs", "30", "--time-limit", "0.2"]
    args += ["--json", str(out), "--quiet"]
    process = subprocess.Popen(
        [sys.executable, "-m", "spherebench.benchmarks", *args, "--scheduler", address],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    journal = Path(f"{out}.journal")
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not journal.exists() or len(journal.read_text().splitlines()) < 4):
        time.sleep(0.05)  # a few runs journaled: the benchmark is under way
    scheduler = processes.started[-2]
    os.killpg(scheduler.pid, signal.SIGKILL)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 1, stderr
    errors = [line for line in stderr.splitlines() if not line.startswith("note:")]
    assert len(errors) == 1 and errors[0].startswith("InfrastructureError: --scheduler " + address), stderr
    assert not out.exists()
    kept = [json.loads(line) for line in journal.read_text().splitlines()[1:]]
    assert kept and all(r["status"] != "error" for r in kept if "status" in r)  # the lost runs are no results
    # the rest, here: every run once, none an error
    status, _, stderr = bench_status(*args, "--resume")
    assert status == 0, stderr
    runs = json.loads(out.read_text())["runs"]
    assert sorted(r["run"] for r in runs) == list(range(30)) and all(r["status"] != "error" for r in runs)


def test_dask_is_imported_only_in_the_cluster_client_and_worker():
    from test_layers import GRAPH

    importers = sorted(m for m, found in GRAPH.items() if found["external"] & {"dask", "distributed"})
    assert importers == [
        "spherebench.benchmarks.running.cluster.client",
        "spherebench.benchmarks.running.cluster.worker",
    ]


# --------------------------------------------------------------------------- on a real cluster


def test_a_cluster_run_equals_a_local_run(scheduler, tmp_path):
    """Same seeds, same paths, statuses and counts; the same files; each record names its host."""
    common = ["run", str(WORLDS / "crowded.json"), "--planners", ",".join(REPRODUCIBLE), "--runs", "3"]
    common += ["--iterations", "300", "--quiet"]
    status, table, stderr = bench_status(*common, "--json", str(tmp_path / "local.json"))
    assert status == 0, stderr
    status, cluster_table, stderr = bench_status(
        *common, "--json", str(tmp_path / "cluster.json"), "--csv", str(tmp_path / "cluster.csv"), "--scheduler",
        scheduler,
    )  # fmt: skip
    assert status == 0, stderr
    assert f"note: --scheduler {scheduler}: 2 Dask workers, 2 runs at once" in stderr
    local = json.loads((tmp_path / "local.json").read_text())
    remote = json.loads((tmp_path / "cluster.json").read_text())
    assert [(r["planner"], r["run"]) for r in remote["runs"]] == [(r["planner"], r["run"]) for r in local["runs"]]
    for ours, theirs in zip(local["runs"], remote["runs"]):
        assert ours["status"] == "exact"
        for key in SAME:
            assert ours[key] == theirs[key], (ours["planner"], ours["run"], key)
        costs = [c for _, c in ours["cost_history"] or []]
        assert costs == [c for _, c in theirs["cost_history"] or []]
        assert theirs["host"] == ours["host"] == socket.gethostname()
    workers = remote["environment"]["cluster"]["workers"]
    assert remote["environment"]["cluster"]["scheduler"] == scheduler
    assert len(workers) == 2 and all(w["nthreads"] == 1 and w["address"].startswith("tcp://") for w in workers)
    assert "cluster" not in local["environment"]
    assert remote["settings"] == local["settings"]
    # the table has the same rows, and the CSV one line per run
    assert [line.split()[:3] for line in cluster_table.splitlines()] == [
        line.split()[:3] for line in table.splitlines()
    ]
    assert len((tmp_path / "cluster.csv").read_text().splitlines()) == 1 + len(local["runs"])


def test_a_planner_that_hangs_crashes_or_raises_never_takes_a_worker_down(session):
    """Each run is in its own isolated process on the Dask worker: timeout and error, and the benchmark goes on."""
    from spherebench import planner as registry

    faulty = (faulty_planners.HangingPlanner, faulty_planners.DyingPlanner, faulty_planners.RaisingPlanner)
    for cls in faulty:
        register(cls.name, cls)
    try:
        world = load_world(WORLDS / "single.json")
        result = run_benchmark(
            [WorldEntry(world)], ["hanger", "dier", "raiser", "astar"], runs=2, time_limit_s=0.2, cluster=session
        )
    finally:
        for cls in faulty:
            registry._REGISTRY.pop(cls.name, None)
    statuses = [(r["planner"], r["status"]) for r in result.records]
    assert (
        statuses
        == [("hanger", "timeout")] * 2 + [("dier", "error")] * 2 + [("raiser", "error")] * 2 + [("astar", "exact")] * 2
    )
    assert "killed at the hard limit" in result.records[0]["message"]
    assert "died" in result.records[2]["message"]
    assert "planner bug on purpose" in result.records[4]["message"]
    assert len(session.client.scheduler_info()["workers"]) == 2


def test_a_worker_killed_mid_benchmark_loses_and_repeats_no_run(session, tmp_path):
    """SIGKILL of a busy Dask worker: its batch is rerun elsewhere; every run is recorded exactly once."""
    pids = session.client.run(os.getpid)
    killed: list[int] = []
    calls: list[tuple] = []

    def on_record(record, done, total):
        calls.append((record["planner"], record["run"]))
        if len(calls) == 2 and not killed:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    result = run_benchmark(
        crowded(), ["rrtstar", "astar"], runs=12, time_limit_s=0.25, cluster=session, on_record=on_record
    )
    assert killed
    keys = [(r["planner"], r["run"]) for r in result.records]
    expected = [(p, r) for p in ("rrtstar", "astar") for r in range(12)]
    assert keys == expected and sorted(calls) == sorted(expected)  # each once, in the records and the journal
    assert result.not_run == 0 and not result.interrupted
    assert {r["status"] for r in result.records} == {"exact"}, [r["message"] for r in result.records]


def test_ctrl_c_writes_what_finished_and_resume_finishes_on_the_cluster_or_here(scheduler, tmp_path):
    out = tmp_path / "out.json"
    args = ["run", str(WORLDS / "crowded.json"), "--planners", "rrtstar,astar", "--runs", "12"]
    args += ["--time-limit", "0.3", "--json", str(out), "--quiet"]
    process = subprocess.Popen(
        [sys.executable, "-m", "spherebench.benchmarks", *args, "--scheduler", scheduler],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    journal = Path(f"{out}.journal")
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not journal.exists() or len(journal.read_text().splitlines()) < 4):
        time.sleep(0.05)  # a few runs journaled: the benchmark is under way
    os.killpg(process.pid, signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    document = json.loads(out.read_text())
    done = len(document["runs"])
    assert 0 < done < 24 and document["interrupted"] == {"runs_not_finished": 24 - done}
    assert f"interrupted: {done} runs finished and kept in {out}" in stderr
    # the rest on the cluster, then again here: only what is missing is run
    status, _, stderr = bench_status(*args, "--resume", "--scheduler", scheduler)
    assert status == 0, stderr
    assert f"resumed: {done} runs reused from {out}, {24 - done} run now" in stderr
    document = json.loads(out.read_text())
    keys = [(r["planner"], r["run"]) for r in document["runs"]]
    assert keys == [(p, r) for p in ("rrtstar", "astar") for r in range(12)] and "interrupted" not in document
    status, _, stderr = bench_status(*args, "--resume")
    assert status == 0 and "resumed: 24 runs reused" in stderr and ", 0 run now" in stderr


def test_local_workers_for_one_call(tmp_path):
    out = tmp_path / "out.json"
    status, table, stderr = bench_status(
        "run", "crowded", "--planners", "astar,rrtconnect", "--runs", "3", "--json", str(out), "--scheduler", "local:2"
    )
    assert status == 0, stderr
    assert "note: --scheduler local:2: 2 Dask workers, 2 runs at once" in stderr
    document = json.loads(out.read_text())
    assert [r["status"] for r in document["runs"]] == ["exact"] * 6
    assert len(document["environment"]["cluster"]["workers"]) == 2
    assert "crowded  astar" in table


def test_a_cluster_without_workers_is_one_line_and_no_file(processes, capsys, tmp_path):
    address = processes.scheduler("empty-scheduler")
    out = tmp_path / "out.json"
    status, stdout, stderr = bench_here(capsys, "run", "crowded", "--scheduler", address, "--json", str(out))
    assert (status, stdout) == (2, "")
    assert stderr.count("\n") == 1
    assert stderr.startswith(f"UsageError: --scheduler {address}: the Dask cluster has no workers")
    assert list(tmp_path.iterdir()) == []


def test_a_worker_with_another_version_is_refused(processes, capsys, tmp_path):
    """A real mismatch: the worker's Python imports a copy of the packages with another version."""
    copy = installed_copy(tmp_path / "other")
    version = copy / "spherebench" / "version.py"
    version.write_text(version.read_text().replace('__version__ = "', '__version__ = "9.9.9-other-', 1))
    address = processes.scheduler("mismatch-scheduler")
    processes.worker(address, "mismatch-worker", env={"PYTHONPATH": str(copy)})
    wait_for_workers(address, 1)
    out = tmp_path / "out.json"
    status, stdout, stderr = bench_here(capsys, "run", "crowded", "--scheduler", address, "--json", str(out))
    import spherebench

    assert (status, stdout) == (2, "")
    assert stderr.count("\n") == 1
    assert stderr.startswith(f"UsageError: --scheduler {address}: worker tcp://127.0.0.1:")
    assert f"has spherebench 9.9.9-other-{spherebench.__version__}, ompl " in stderr
    assert f"this machine spherebench {spherebench.__version__}, ompl " in stderr
    assert not out.exists() and not Path(f"{out}.journal").exists()


def test_configurations_travel_to_the_cluster(tmp_path):
    """Named and swept configurations of one planner run on Dask workers as here: same names, parameters, paths."""
    common = ["run", "crowded", "--config", "fine=astar:step=0.25", "--sweep", "rrtconnect.range=1,2"]
    common += ["--planners", "astar,fine,rrtconnect", "--runs", "2", "--quiet"]
    status, _, stderr = bench_status(*common, "--json", str(tmp_path / "local.json"))
    assert status == 0, stderr
    status, _, stderr = bench_status(*common, "--json", str(tmp_path / "cluster.json"), "--scheduler", "local:2")
    assert status == 0, stderr
    local = json.loads((tmp_path / "local.json").read_text())["runs"]
    remote = json.loads((tmp_path / "cluster.json").read_text())["runs"]
    keys = ("config", "planner", "run", "seed", "params", "status", "path", "world_sha256")
    assert [{k: r[k] for k in keys} for r in remote] == [{k: r[k] for k in keys} for r in local]
    assert [r["config"] for r in remote[::2]] == ["astar", "fine", "rrtconnect[range=1]", "rrtconnect[range=2]"]
