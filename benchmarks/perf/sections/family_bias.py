"""How fair the generated families are to the A*: worlds it fails although a proof of a path exists.

``python -m spherebench.benchmarks.perf.sections.family_bias [--count 100] [--seed 1]`` generates
``count`` worlds of each family (as ``bench generate`` does: each kept only with a proof found by
its witness, ``astar-w1`` at a fifth of the default step, or seeded RRT-Connect) and runs the default
``astar`` on each.  It prints, per family, how many worlds each proof method proved and how many the
default ``astar`` fails (docs/families.md quotes the figures).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter

from spherebench.benchmarks.worlds.families import FAMILIES, family, resolve_params
from spherebench.benchmarks.worlds.families.build import generate
from spherebench.planner import Budget, Problem, make_planner
from spherebench.world import world_from_dict


def measure(count: int, seed: int) -> list[dict]:
    rows = []
    for name in FAMILIES:
        chosen = family(name)
        params = resolve_params(name, [])
        methods: Counter[str] = Counter()
        failed = []
        for index in range(count):
            made = generate(chosen, params, seed, index)
            methods[made.data["generator"]["proof"]["method"]] += 1
            world = world_from_dict(made.data, source=made.name)
            result = make_planner("astar").plan(Problem(world), Budget(30.0))
            if not result.solved:
                failed.append((made.name, result.status.value))
        rows.append({"family": name, "worlds": count, "proofs": dict(methods), "astar_failed": failed})
        print(
            f"{name}: {count} worlds, proven by {dict(methods)}; default astar fails {len(failed)}"
            + (
                f" ({', '.join(f'{n} {s}' for n, s in failed[:5])}{', ...' if len(failed) > 5 else ''})"
                if failed
                else ""
            ),
            flush=True,
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m spherebench.benchmarks.perf.sections.family_bias")
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    measure(args.count, args.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
