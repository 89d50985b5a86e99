"""What a user would do instead of Spherebench's A*, on the same worlds.

Each alternative plans on the same lattice as the A* (nodes ``start + step *
(i, j, k)``, 26 neighbours, unweighted A* with a Euclidean heuristic), from
the start to the lattice node nearest the goal, and reports the time it spent
building its graph or grid and the time it spent searching.  Their lattice is
built the fast way a careful numpy user would: every node of the bounding
cube tested against the boundary at once, then each obstacle marking the
nodes inside its grown sphere (a box of the lattice per obstacle, not every
node against every obstacle).  The graph and grid alternatives check nodes
only, not the motions between them, which is less work than the A*'s exact
test of every edge: the comparison favours them.

* ``networkx``: build the lattice graph (valid nodes, an edge between valid
  neighbours), then ``networkx.astar_path``;
* ``pathfinding3d``: a walkability grid, then ``AStarFinder`` with diagonal
  moves (it checks nodes only, not the motions between them);
* ``python_motion_planning``: its 3D ``Grid`` with obstacle cells, then its
  ``AStar`` (numba kernels; the first call in a process pays the JIT or
  cache load, reported apart as ``warmup_s``);
* ``heapq``: a plain heapq A* checking each expanded node's 26 motions with
  numpy against every obstacle (the exact rule, as spherebench.geometry);
* ``vamp``: not a lattice planner but the fast one a user would pick, VAMP's
  vectorized RRT-Connect (``pip install vamp-planner``): its build is the
  world turned into VAMP's environment and bounds, its search the wall time
  of one ``rrtc`` call; its path is re-checked with the exact rule
  (``extras["path_valid"]``).  Target 1 (against lattice planners) leaves it
  out; ``spherebench.benchmarks.perf.sections.limits.vamp_headline`` compares it properly.

They are optional: installed by ``pip install '.[perf]'`` (VAMP apart, see
docs/performance.md); one that is not installed is reported as such.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field

import numpy as np

from spherebench.world import World


@dataclass
class Outcome:
    """One alternative on one world: seconds spent building and searching."""

    method: str
    build_s: float | None = None
    search_s: float | None = None
    warmup_s: float | None = None
    solved: bool | None = None
    expansions: int | None = None
    note: str = ""
    extras: dict = field(default_factory=dict)

    @property
    def total_s(self) -> float | None:
        if self.build_s is None or self.search_s is None:
            return None
        return self.build_s + self.search_s


# ------------------------------------------------------------------ the lattice, vectorised


@dataclass
class Lattice:
    """Every lattice point in the boundary's bounding cube, and which are valid."""

    world: World
    step: float
    low: np.ndarray  # (3,) int: smallest index per axis
    shape: tuple  # points per axis
    valid: np.ndarray  # shape bool: point rule

    def index_of(self, point) -> tuple[int, int, int]:
        """Grid index of the lattice node nearest ``point``."""
        rel = np.rint((np.asarray(point, float) - np.asarray(self.world.start)) / self.step).astype(int)
        return tuple(int(v) for v in rel - self.low)

    def points(self, grid_index: np.ndarray) -> np.ndarray:
        return np.asarray(self.world.start) + self.step * (grid_index + self.low)


def build_lattice(world: World, step: float) -> Lattice:
    """The point rule on every node of the boundary's bounding cube (what a grid planner needs)."""
    start, centre, radius = np.asarray(world.start), np.asarray(world.boundary.center), world.boundary.radius
    low = np.ceil((centre - radius - start) / step).astype(int)
    high = np.floor((centre + radius - start) / step).astype(int)
    shape = tuple(int(v) for v in high - low + 1)
    axes = [start[a] + step * (np.arange(shape[a]) + low[a]) for a in range(3)]
    # inside the shrunk boundary, one axis at a time (broadcast, never an (n, 3) array)
    reach = (
        ((axes[0] - centre[0]) ** 2)[:, None, None]
        + ((axes[1] - centre[1]) ** 2)[None, :, None]
        + ((axes[2] - centre[2]) ** 2)[None, None, :]
    )
    valid = np.sqrt(reach) <= radius - world.safety_rim
    grown = world.obstacle_radii + world.safety_rim
    for c, g in zip(world.obstacle_centers, grown):
        lo = np.maximum(np.ceil((c - g - start) / step).astype(int) - low, 0)
        hi = np.minimum(np.floor((c + g - start) / step).astype(int) - low, np.array(shape) - 1)
        if np.any(hi < lo):
            continue
        box = tuple(slice(lo[a], hi[a] + 1) for a in range(3))
        gap = (
            ((axes[0][box[0]] - c[0]) ** 2)[:, None, None]
            + ((axes[1][box[1]] - c[1]) ** 2)[None, :, None]
            + ((axes[2][box[2]] - c[2]) ** 2)[None, None, :]
        )
        valid[box] &= np.sqrt(gap) > g
    return Lattice(world, step, low, shape, valid)


DIRECTIONS = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) if (dx, dy, dz) != (0, 0, 0)]
HALF_DIRECTIONS = [d for d in DIRECTIONS if d > (0, 0, 0)]  # one of each opposite pair


def _endpoints(world: World, step: float) -> tuple[Lattice, tuple, tuple]:
    lattice = build_lattice(world, step)
    return lattice, lattice.index_of(world.start), lattice.index_of(world.goal)


# ------------------------------------------------------------------ networkx


def run_networkx(world: World, step: float) -> Outcome:
    import networkx as nx

    t0 = time.perf_counter()
    lattice, source, target = _endpoints(world, step)
    shape = np.array(lattice.shape)
    flat = lambda index: (index[..., 0] * shape[1] + index[..., 1]) * shape[2] + index[..., 2]  # noqa: E731
    graph = nx.Graph()
    valid_index = np.argwhere(lattice.valid)
    graph.add_nodes_from(flat(valid_index).tolist())  # plain int nodes: the cheapest to hash
    for d in HALF_DIRECTIONS:
        other = valid_index + d
        inside = np.all((other >= 0) & (other < shape), axis=1)
        a, b = valid_index[inside], other[inside]
        both = lattice.valid[tuple(b.T)]
        weight = step * math.sqrt(sum(v * v for v in d))
        graph.add_weighted_edges_from(zip(flat(a[both]).tolist(), flat(b[both]).tolist(), [weight] * int(both.sum())))
    t1 = time.perf_counter()

    def coordinates(node):
        rest, k = divmod(node, int(shape[2]))
        i, j = divmod(rest, int(shape[1]))
        return i, j, k

    def heuristic(u, v):
        return step * math.dist(coordinates(u), coordinates(v))

    try:
        path = nx.astar_path(
            graph, int(flat(np.array(source))), int(flat(np.array(target))), heuristic=heuristic, weight="weight"
        )
        solved = len(path) > 0
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        solved = False
    t2 = time.perf_counter()
    return Outcome(
        "networkx",
        build_s=t1 - t0,
        search_s=t2 - t1,
        solved=solved,
        extras={"nodes": graph.number_of_nodes(), "edges": graph.number_of_edges()},
    )


# ------------------------------------------------------------------ pathfinding3d


def run_pathfinding3d(world: World, step: float) -> Outcome:
    from pathfinding3d.core.diagonal_movement import DiagonalMovement
    from pathfinding3d.core.grid import Grid
    from pathfinding3d.finder.a_star import AStarFinder

    t0 = time.perf_counter()
    lattice, source, target = _endpoints(world, step)
    grid = Grid(matrix=lattice.valid.astype(int).tolist())  # nested lists: its per-cell reads are cheap
    t1 = time.perf_counter()
    finder = AStarFinder(diagonal_movement=DiagonalMovement.always, time_limit=600, max_runs=float("inf"))
    path, runs = finder.find_path(grid.node(*source), grid.node(*target), grid)
    t2 = time.perf_counter()
    return Outcome("pathfinding3d", build_s=t1 - t0, search_s=t2 - t1, solved=len(path) > 0, expansions=runs)


# ------------------------------------------------------------------ python_motion_planning


def run_python_motion_planning(world: World, step: float, *, repeats: int = 2) -> Outcome:
    from python_motion_planning.common import TYPES, Grid
    from python_motion_planning.path_planner.graph_search.a_star import AStar

    def once():
        t0 = time.perf_counter()
        lattice, source, target = _endpoints(world, step)
        low = np.asarray(world.start) + step * lattice.low - step / 2  # cell centres on our lattice
        bounds = [[low[a], low[a] + step * lattice.shape[a]] for a in range(3)]
        grid = Grid(bounds=bounds, resolution=step)
        grid.type_map[~lattice.valid] = TYPES.OBSTACLE
        t1 = time.perf_counter()
        path, info = AStar(map_=grid, start=source, goal=target).plan()
        t2 = time.perf_counter()
        return t1 - t0, t2 - t1, bool(info.get("success")), len(info.get("expand", {}))

    first = once()
    rest = [once() for _ in range(max(0, repeats - 1))]
    build_s = min([first[0]] + [r[0] for r in rest])
    search_s = min([r[1] for r in rest]) if rest else first[1]
    return Outcome(
        "python_motion_planning",
        build_s=build_s,
        search_s=search_s,
        warmup_s=max(0.0, first[0] + first[1] - build_s - search_s),
        solved=first[2],
        expansions=first[3],
    )


# ------------------------------------------------------------------ plain heapq A*


def run_heapq(world: World, step: float, *, time_limit_s: float = 60.0) -> Outcome:
    """A textbook heapq A* (weight 1) on the lattice, numpy-checking each node's 26 motions."""
    t0 = time.perf_counter()
    start, goal = np.asarray(world.start, float), np.asarray(world.goal, float)
    directions = np.array(DIRECTIONS)
    costs = step * np.linalg.norm(directions, axis=1)
    centre, wall = np.asarray(world.boundary.center), world.boundary.radius - world.safety_rim
    centres, grown = world.obstacle_centers, world.obstacle_radii + world.safety_rim
    target = tuple(np.rint((goal - start) / step).astype(int).tolist())
    open_heap = [(float(np.linalg.norm(goal - start)), 0, (0, 0, 0))]
    g = {(0, 0, 0): 0.0}
    closed = set()
    counter = expansions = 0
    solved = False
    while open_heap:
        if expansions % 64 == 0 and time.perf_counter() - t0 > time_limit_s:
            break
        _, _, node = heapq.heappop(open_heap)
        if node in closed:
            continue
        closed.add(node)
        if node == target:
            solved = True
            break
        expansions += 1
        p = start + step * np.array(node)
        q = p + step * directions
        ok = np.linalg.norm(q - centre, axis=1) <= wall
        if len(centres):
            d = q - p
            t = np.clip((d @ (centres - p).T) / np.einsum("ij,ij->i", d, d)[:, None], 0, 1)
            closest = p + t[:, :, None] * d[:, None, :]
            ok &= np.all(np.linalg.norm(closest - centres[None], axis=2) > grown, axis=1)
        for n in np.flatnonzero(ok):
            nxt = (node[0] + int(directions[n, 0]), node[1] + int(directions[n, 1]), node[2] + int(directions[n, 2]))
            if nxt in closed:
                continue
            cost = g[node] + costs[n]
            if cost < g.get(nxt, math.inf):
                g[nxt] = cost
                counter += 1
                heapq.heappush(open_heap, (cost + float(np.linalg.norm(q[n] - goal)), counter, nxt))
    t1 = time.perf_counter()
    note = "" if solved or not open_heap else f"stopped at the {time_limit_s:g} s limit"
    return Outcome("heapq", build_s=0.0, search_s=t1 - t0, solved=solved, expansions=expansions, note=note)


# ------------------------------------------------------------------ VAMP's RRT-Connect


def run_vamp(world: World, step: float) -> Outcome:
    """VAMP's RRT-Connect once (``step`` unused: it samples, no lattice); its path re-checked exactly."""
    import vamp

    from spherebench.benchmarks.perf.sections.limits.vamp_headline import RecheckTally, vamp_once, vamp_setup

    t0 = time.perf_counter()
    setup = vamp_setup(vamp, world)
    build_s = time.perf_counter() - t0
    vamp_once(setup, 0)  # untimed: first-call costs
    run = vamp_once(setup, 1)
    valid = RecheckTally().add(world, run["path"]) if run["solved"] else None
    return Outcome(
        "vamp",
        build_s=build_s,
        search_s=run["wall_s"],
        solved=run["solved"],
        note="RRT-Connect (sampling, not a lattice); not in target 1",
        extras={"vamp_nanoseconds_s": run["solve_s"], "path_valid": valid},
    )


RUNNERS = {
    "networkx": run_networkx,
    "pathfinding3d": run_pathfinding3d,
    "python_motion_planning": run_python_motion_planning,
    "heapq": run_heapq,
    "vamp": run_vamp,
}

LATTICE_RUNNERS = ("networkx", "pathfinding3d", "python_motion_planning", "heapq")
"""The alternatives that plan on the A*'s lattice: the ones target 1 compares against."""

PACKAGES = {
    "networkx": "networkx",
    "pathfinding3d": "pathfinding3d",
    "python_motion_planning": "python_motion_planning",
    "heapq": None,
    "vamp": "vamp",
}


def available(method: str) -> bool:
    """Is the package behind ``method`` installed (and, for VAMP, able to run on this processor)?"""
    package = PACKAGES[method]
    if package is None:
        return True
    if method == "vamp":  # importing a build for another processor kills the process: ask a child
        from spherebench.benchmarks.perf.sections.limits.vamp_headline import vamp_status

        return vamp_status()[0]
    import importlib.util

    return importlib.util.find_spec(package) is not None


def missing_note(method: str) -> str:
    """Why ``method`` is not run, in one line."""
    if method == "vamp":
        from spherebench.benchmarks.perf.sections.limits.vamp_headline import vamp_status

        return vamp_status()[1].replace("VAMP section skipped: ", "")
    return "not installed: pip install '.[perf]'"
