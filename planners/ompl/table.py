"""The OMPL planner table: every geometric planner of OMPL 2.0.1's bindings, as plain data.

OMPL 2.0.1's bindings cannot report a planner's specs or parameters, so this
module declares them: one ``OmplPlannerInfo`` per planner with its class name,
its parameters as ``ParamSpec`` data (names as in OMPL's ``declareParam``,
defaults OMPL's, ranges OMPL's where it gives one; ``tests/test_ompl_planners.py``
compares the defaults with OMPL's getters), the OMPL setter of each parameter,
a summary, and what the planner can do (its capability flags).  It imports no
OMPL: ``spherebench.planners.ompl.adapter``, the adapter that runs these planners, is the only
module that does, and re-exports everything here.

Reproducibility (``reproducible``).  A run seeds OMPL before its planner is
made, so a planner that stops at its first solution gives the same path for
the same seed whatever the load ("yes", while it finishes within the time
limit).  A single-threaded anytime planner gives the same first solution
("first solution"), and its whole path too under an iteration budget
(``Budget.iterations``); under the clock alone, what it finds after the first
solution depends on how much work fits in the time limit.  PRM and PRM* grow
their roadmap in timed phases and check it from a second thread (``threaded``):
no promise at all ("no"), and, since a Python termination condition deadlocks
them, they keep the time limit under an iteration budget.

Facts of OMPL 2.0.1 the table records (each found by probing the planner in a
child process):

* some optimizing planners take the length objective only: with a Python
  objective PRM's solution thread deadlocks, FMT and BFMT find no path with
  the clearance objective (they need an additive cost), and AORRTC measures
  its paths by length internally;
* BIT*'s ``delay_rewiring_to_first_solution`` and ``use_strict_queue_ordering``
  are left out: 2.0.1 says "this option no longer has any effect";
* AORRTC reports no planner data (``reports_graph``), ignores cost thresholds
  (``honours_threshold``) and crashes in a ``solve()`` that follows one stopped
  mid-search (``resumable``);
* the KPIECE family's ``min_valid_path_fraction`` is never used: the bindings
  answer its 3-argument ``checkMotion`` with the 2-argument one (the exact
  motion check accepts or rejects a motion whole).
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass
from typing import Any

from spherebench.errors import ParameterError
from spherebench.planner import ParamSpec

OBJECTIVES = ("length", "clearance")
REPRODUCIBILITY = ("yes", "first solution", "no")


@dataclass(frozen=True)
class ChoiceSpec(ParamSpec):
    """A parameter that takes one of a few words (e.g. the objective)."""

    choices: tuple[str, ...] = ()

    def check(self, value: Any, planner: str) -> Any:
        if value not in self.choices:
            raise ParameterError(
                f"{planner}: parameter {self.name} must be one of {', '.join(self.choices)}, got {value!r}"
            )
        return value

    def describe_range(self) -> str:
        return "|".join(self.choices)


# what happens to a planner object between two runs on one set-up (OmplPlannerInfo.between_runs)
BETWEEN_RUNS = ("clear", "replace", "new")


@dataclass(frozen=True)
class OmplPlannerInfo:
    """What the toolkit knows about one OMPL planner class (the bindings cannot report specs).

    ``setters`` maps each toolkit parameter to the suffix of OMPL's
    ``set...``/``get...`` methods; every parameter in ``params`` except the
    objective has one.  The flags after ``summary`` are given by keyword.
    """

    name: str  # the toolkit's name (lower-case class name)
    class_name: str  # the class in ompl.geometric
    params: tuple[ParamSpec, ...]
    setters: dict[str, str]
    summary: str
    _: KW_ONLY
    asymptotically_optimal: bool
    anytime: bool  # keeps improving its solution until the time limit
    reproducible: str  # same seed, same path: "yes", "first solution" or "no" (module docstring)
    threaded: bool = False  # grows its roadmap in a second thread (PRM, PRM*)
    reports_graph: bool = True  # getPlannerData describes the planner's graph (not AORRTC's)
    honours_threshold: bool = True  # solve() returns once the cost threshold is met (not AORRTC)
    resumable: bool = True  # solve() may be called again after a timed-out call (not AORRTC)
    # What happens to the planner object between two runs on one set-up (BETWEEN_RUNS):
    # "clear": it is kept and clear()ed, and what follows is what a fresh set-up would do (tested);
    # "replace": clear() leaves state that steers the next run (RRT-Connect: which tree grows
    #   next), but nothing the planner draws at random while it is built reaches its path
    #   (tested), so a new object is made before the run's clock starts, as clear() would be;
    # "new": clear() leaves state, and so do the random generators the planner makes when it is
    #   built (RRT, RRT*, KPIECE1 ...; the bindings cannot reseed them), so a new object is made
    #   on the run's clock, after the run's seed is set.
    between_runs: str = "new"

    def __post_init__(self):
        if self.reproducible not in REPRODUCIBILITY:
            raise ValueError(f"{self.name}: reproducible must be one of {REPRODUCIBILITY}, got {self.reproducible!r}")
        if self.between_runs not in BETWEEN_RUNS:
            raise ValueError(f"{self.name}: between_runs must be one of {BETWEEN_RUNS}, got {self.between_runs!r}")
        if self.threaded and self.reproducible != "no":
            raise ValueError(f"{self.name}: a threaded planner cannot be reproducible")
        missing = [s.name for s in self.params if s.name != "objective" and s.name not in self.setters]
        if missing:
            raise ValueError(f"{self.name}: no setter for {', '.join(missing)}")


# --------------------------------------------------------------------------- parameters
# Parameter names are OMPL's own (its declareParam names); defaults are OMPL's
# (checked against the getters by tests/test_ompl_planners.py); ranges follow
# OMPL's declared ranges where it gives one.

_OBJECTIVE = ChoiceSpec(
    "objective",
    "length",
    kind=str,
    doc="what the planner optimizes: path length (shorter is better) or minimum clearance (larger is better)",
    choices=OBJECTIVES,
)


def _length_only(why: str) -> ChoiceSpec:
    return ChoiceSpec(
        "objective",
        "length",
        kind=str,
        doc=f"what the planner optimizes: path length only ({why})",
        choices=("length",),
    )


# Why some optimizing planners take the length objective only (each found by probing 2.0.1):
_PRM_LENGTH = _length_only("with a Python objective PRM's solution thread deadlocks")
_FMT_LENGTH = _length_only("with the clearance objective it finds no path; FMT needs an additive cost")
_AORRTC_LENGTH = _length_only("AORRTC measures its paths by length internally and finds none otherwise")


def _float(name, default, low=None, high=None, doc="", low_inclusive=True):
    return ParamSpec(name, default, kind=float, low=low, high=high, low_inclusive=low_inclusive, doc=doc)


def _int(name, default, low=None, high=None, doc=""):
    return ParamSpec(name, default, kind=int, low=low, high=high, doc=doc)


def _bool(name, default, doc=""):
    return ParamSpec(name, default, kind=bool, doc=doc)


_RANGE = _float(
    "range",
    0.0,
    0.0,
    None,
    "longest motion one extension makes; 0 = OMPL's automatic choice (0.2 x the space's extent)",
)
_GOAL_BIAS = _float("goal_bias", 0.05, 0.0, 1.0, "probability of sampling the goal")
_INTERMEDIATE = _bool("intermediate_states", False, "add the states along each extension to the tree")


def _rrtstar_params(*, pruning: bool, informed: bool, ordered: bool, batch: int) -> tuple[ParamSpec, ...]:
    return (
        _RANGE,
        _GOAL_BIAS,
        _float("rewire_factor", 1.1, 1.0, 2.0, "scales the rewiring radius (or k) over its theoretical minimum"),
        _bool("use_k_nearest", True, "rewire to the k nearest neighbours instead of a radius"),
        _bool("delay_collision_checking", True, "check a rewiring motion only when it would be chosen"),
        _bool("tree_pruning", pruning, "prune the tree of states that cannot improve the solution"),
        _float("prune_threshold", 0.05, 0.0, 1.0, "relative cost improvement that triggers pruning"),
        _bool(
            "informed_sampling", informed, "sample only the informed subset (cannot be combined with sample_rejection)"
        ),
        _bool("sample_rejection", False, "reject samples that cannot improve the solution"),
        _bool("new_state_rejection", False, "reject new states that cannot improve the solution"),
        _bool("use_admissible_heuristic", True, "admissible cost-to-come estimate when pruning and rejecting"),
        _bool(
            "pruned_measure",
            pruning,
            "use the measure of the pruned subproblem for the rewiring radius "
            "(needs informed_sampling and tree_pruning)",
        ),
        _int("number_sampling_attempts", 100, 10, 100000, "attempts to draw an informed sample"),
        _bool("ordered_sampling", ordered, "draw samples in batches ordered by heuristic cost"),
        _int("ordering_batch_size", batch, 1, 1000000, "batch size of ordered sampling"),
        _OBJECTIVE,
    )


_RRTSTAR_SETTERS = {
    "range": "Range",
    "goal_bias": "GoalBias",
    "rewire_factor": "RewireFactor",
    "use_k_nearest": "KNearest",
    "delay_collision_checking": "DelayCC",
    "tree_pruning": "TreePruning",
    "prune_threshold": "PruneThreshold",
    "pruned_measure": "PrunedMeasure",
    "informed_sampling": "InformedSampling",
    "sample_rejection": "SampleRejection",
    "new_state_rejection": "NewStateRejection",
    "use_admissible_heuristic": "AdmissibleCostToCome",
    "number_sampling_attempts": "NumSamplingAttempts",
    "ordered_sampling": "OrderedSampling",
    "ordering_batch_size": "BatchSize",
}


def _fmt_params(*, radius_multiplier: float, heuristics: bool, k_name: str) -> tuple[ParamSpec, ...]:
    return (
        _int("num_samples", 1000, 10, 1000000, "states sampled before the search"),
        _float("radius_multiplier", radius_multiplier, 0.1, 50.0, "scales the connection radius"),
        _bool(k_name, True, "connect to the k nearest samples instead of a radius"),
        _bool("cache_cc", True, "remember the outcome of every motion check"),
        _bool("heuristics", heuristics, "order the search with the cost-to-go heuristic"),
        _bool("extended_fmt", True, "keep adding samples when the first batch holds no solution"),
        _float(
            "free_space_volume",
            None,
            0.0,
            None,
            "free-space volume used for the connection radius; default: OMPL's (the whole state space's measure)",
            low_inclusive=False,
        ),
        _FMT_LENGTH,
    )


def _fmt_setters(k_name: str) -> dict[str, str]:
    return {
        "num_samples": "NumSamples",
        "radius_multiplier": "RadiusMultiplier",
        k_name: "NearestK",
        "cache_cc": "CacheCC",
        "heuristics": "Heuristics",
        "extended_fmt": "ExtendedFMT",
        "free_space_volume": "FreeSpaceVolume",
    }


_BORDER = _float("border_fraction", 0.9, 0.0, 1.0, "share of expansions that start from border cells")
_FAILED_FACTOR = _float(
    "failed_expansion_score_factor",
    0.5,
    0.0,
    1.0,
    "factor applied to a cell's score when an expansion from it fails",
    low_inclusive=False,
)


def _min_valid(default: float) -> ParamSpec:
    return _float(
        "min_valid_path_fraction",
        default,
        0.0,
        1.0,
        "smallest valid fraction of a motion that is "
        "kept (never used here: the exact motion check accepts or rejects a motion whole)",
        low_inclusive=False,
    )


_KPIECE_SETTERS = {
    "range": "Range",
    "goal_bias": "GoalBias",
    "border_fraction": "BorderFraction",
    "failed_expansion_score_factor": "FailedExpansionCellScoreFactor",
    "min_valid_path_fraction": "MinValidPathFraction",
}

_BITSTAR_PARAMS = (
    _float("rewire_factor", 1.1, 1.0, 3.0, "scales the connection radius (or k)"),
    _int("samples_per_batch", 100, 1, 1000000, "states added per batch"),
    _bool("use_k_nearest", True, "connect to the k nearest instead of a radius"),
    _bool("use_graph_pruning", True, "prune the graph when the solution improves"),
    _float(
        "prune_threshold_as_fractional_cost_change", 0.05, 0.0, 1.0, "relative cost improvement that triggers pruning"
    ),
    # delay_rewiring_to_first_solution and use_strict_queue_ordering are left out:
    # 2.0.1 says "this option no longer has any effect" when they are touched
    _bool("use_just_in_time_sampling", False, "sample only as the search needs states"),
    _bool("drop_unconnected_samples_on_prune", False, "discard unconnected samples when pruning"),
    _bool("stop_on_each_solution_improvement", False, "return after every improvement"),
    _bool("find_approximate_solutions", False, "report the nearest approach when no path is found"),
    _OBJECTIVE,
)
_BITSTAR_SETTERS = {
    "rewire_factor": "RewireFactor",
    "samples_per_batch": "SamplesPerBatch",
    "use_k_nearest": "UseKNearest",
    "use_graph_pruning": "Pruning",
    "prune_threshold_as_fractional_cost_change": "PruneThresholdFraction",
    "use_just_in_time_sampling": "JustInTimeSampling",
    "drop_unconnected_samples_on_prune": "DropSamplesOnPrune",
    "stop_on_each_solution_improvement": "StopOnSolnImprovement",
    "find_approximate_solutions": "ConsiderApproximateSolutions",
}

# --------------------------------------------------------------------------- the table
# Planners that stop at their first path are reproducible ("yes"); the anytime ones up to
# their first solution ("first solution"); PRM and PRM* (threaded) not at all.

OMPL_PLANNERS: dict[str, OmplPlannerInfo] = {
    info.name: info
    for info in (
        OmplPlannerInfo(
            "rrt",
            "RRT",
            (_RANGE, _GOAL_BIAS, _INTERMEDIATE),
            {"range": "Range", "goal_bias": "GoalBias", "intermediate_states": "IntermediateStates"},
            "rapidly-exploring random tree",
            asymptotically_optimal=False,
            anytime=False,
            reproducible="yes",
        ),
        OmplPlannerInfo(
            "rrtconnect",
            "RRTConnect",
            (_RANGE, _INTERMEDIATE),
            {"range": "Range", "intermediate_states": "IntermediateStates"},
            "two RRTs, from start and goal, that try to connect",
            asymptotically_optimal=False,
            anytime=False,
            reproducible="yes",
            between_runs="replace",
        ),
        OmplPlannerInfo(
            "rrtstar",
            "RRTstar",
            _rrtstar_params(pruning=False, informed=False, ordered=False, batch=1),
            _RRTSTAR_SETTERS,
            "RRT with rewiring: asymptotically optimal",
            asymptotically_optimal=True,
            anytime=True,
            reproducible="first solution",
        ),
        OmplPlannerInfo(
            "informedrrtstar",
            "InformedRRTstar",
            _rrtstar_params(pruning=True, informed=True, ordered=False, batch=1),
            _RRTSTAR_SETTERS,
            "RRT* that samples only where a better path can lie",
            asymptotically_optimal=True,
            anytime=True,
            reproducible="first solution",
        ),
        OmplPlannerInfo(
            "sorrtstar",
            "SORRTstar",
            _rrtstar_params(pruning=True, informed=True, ordered=True, batch=100),
            _RRTSTAR_SETTERS,
            "informed RRT* with batches of samples ordered by heuristic cost",
            asymptotically_optimal=True,
            anytime=True,
            reproducible="first solution",
        ),
        OmplPlannerInfo(
            "prm",
            "PRM",
            (_int("max_nearest_neighbors", 10, 1, 1000, "neighbours tried per new milestone"), _PRM_LENGTH),
            {"max_nearest_neighbors": "MaxNearestNeighbors"},
            "probabilistic roadmap",
            asymptotically_optimal=False,
            anytime=True,
            reproducible="no",
            threaded=True,
            between_runs="clear",
        ),
        OmplPlannerInfo(
            "prmstar",
            "PRMstar",
            (_PRM_LENGTH,),
            {},
            "PRM whose neighbour count grows with the roadmap: asymptotically optimal",
            asymptotically_optimal=True,
            anytime=True,
            reproducible="no",
            threaded=True,
            between_runs="clear",
        ),
        OmplPlannerInfo(
            "bitstar",
            "BITstar",
            _BITSTAR_PARAMS,
            _BITSTAR_SETTERS,
            "batch informed trees: ordered search over batches of samples",
            asymptotically_optimal=True,
            anytime=True,
            reproducible="first solution",
            between_runs="clear",
        ),
        OmplPlannerInfo(
            "fmt",
            "FMT",
            _fmt_params(radius_multiplier=1.1, heuristics=False, k_name="use_k_nearest"),
            _fmt_setters("use_k_nearest"),
            "fast marching tree over a fixed batch of samples",
            asymptotically_optimal=True,
            anytime=False,
            reproducible="yes",
            between_runs="clear",
        ),
        OmplPlannerInfo(
            "bfmt",
            "BFMT",
            _fmt_params(radius_multiplier=1.0, heuristics=True, k_name="nearest_k"),
            _fmt_setters("nearest_k"),
            "bidirectional fast marching tree",
            asymptotically_optimal=True,
            anytime=False,
            reproducible="yes",
            between_runs="clear",
        ),
        OmplPlannerInfo(
            "kpiece1",
            "KPIECE1",
            (_RANGE, _GOAL_BIAS, _BORDER, _FAILED_FACTOR, _min_valid(0.2)),
            _KPIECE_SETTERS,
            "kinodynamic planning by interior-exterior cell exploration (one tree)",
            asymptotically_optimal=False,
            anytime=False,
            reproducible="yes",
        ),
        OmplPlannerInfo(
            "bkpiece1",
            "BKPIECE1",
            (_RANGE, _BORDER, _FAILED_FACTOR, _min_valid(0.5)),
            _KPIECE_SETTERS,
            "bidirectional KPIECE",
            asymptotically_optimal=False,
            anytime=False,
            reproducible="yes",
            between_runs="clear",
        ),
        OmplPlannerInfo(
            "lbkpiece1",
            "LBKPIECE1",
            (_RANGE, _BORDER, _min_valid(0.5)),
            _KPIECE_SETTERS,
            "lazy bidirectional KPIECE: checks motions only on a candidate path",
            asymptotically_optimal=False,
            anytime=False,
            reproducible="yes",
        ),
        OmplPlannerInfo(
            "aorrtc",
            "AORRTC",
            (_RANGE, _AORRTC_LENGTH),
            {"range": "Range"},
            "asymptotically optimal RRT-Connect",
            asymptotically_optimal=True,
            anytime=True,
            reproducible="first solution",
            reports_graph=False,
            honours_threshold=False,
            resumable=False,
        ),
    )
}

# The table's flags as name lists, in table order (what tests and benchmarks parametrize over)
REPRODUCIBLE = tuple(name for name, info in OMPL_PLANNERS.items() if info.reproducible == "yes")
FIRST_SOLUTION_REPRODUCIBLE = tuple(
    name for name, info in OMPL_PLANNERS.items() if info.reproducible == "first solution"
)
THREADED = tuple(name for name, info in OMPL_PLANNERS.items() if info.threaded)
CLEARED_BETWEEN_RUNS = tuple(name for name, info in OMPL_PLANNERS.items() if info.between_runs == "clear")
REPLACED_BETWEEN_RUNS = tuple(name for name, info in OMPL_PLANNERS.items() if info.between_runs == "replace")
