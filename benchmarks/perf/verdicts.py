"""The speed suite's verdicts and its text report.

``targets`` turns the measured sections into the four targets of the suite
(each figure, its goal, met or not): end-to-end ratio against the fastest
alternative and crowded under 5 ms; at least 500,000 expansions per second;
the big arena under 1 s and 1 GB with sub-logarithmic growth of the check
cost; OMPL from Python within 5x of C++; and, from their own sections, the two
goals against VAMP (``vamp_headline``) and the checker's growth to 100,000
spheres (``checker_scaling``).  ``report`` writes the sections and the
verdicts as the text of perf.log (also printed).
"""

from __future__ import annotations

import numpy as np

from spherebench.benchmarks.perf.sections import alternatives
from spherebench.benchmarks.perf.sections.limits import checker_scaling, vamp_headline

TARGET_END_TO_END_RATIO = 25.0
TARGET_CROWDED_MS = 5.0
TARGET_EXPANSIONS_PER_S = 500_000
TARGET_BIG_ARENA_S = 1.0
TARGET_BIG_ARENA_MB = 1024.0
TARGET_OMPL_RATIO = 5.0


def _geometric_mean(values):
    values = [v for v in values if v]
    return float(np.exp(np.mean(np.log(values)))) if values else None


def targets(results: dict) -> dict:
    found: dict = {}
    rows = results.get("end_to_end")
    if rows:
        per_world: dict[str, list[dict]] = {}
        for row in rows:
            per_world.setdefault(row["world"], []).append(row)
        ratios: dict[str, dict[str, dict]] = {"astar": {}, "astar-w1": {}}
        for world, entries in per_world.items():
            # target 1 is about lattice planners: VAMP (sampling) is in the table, not in this ratio
            alts = [e for e in entries if e["method"] in alternatives.LATTICE_RUNNERS and e.get("total_s")]
            if not alts:
                continue
            fastest = min(alts, key=lambda e: e["total_s"])
            for planner in ratios:
                ours = next(e for e in entries if e["method"] == planner)
                ratios[planner][world] = {
                    "ratio": fastest["total_s"] / ours["total_s"],
                    "fastest": fastest["method"],
                    "fastest_s": fastest["total_s"],
                    "ours_s": ours["total_s"],
                }
        crowded = next((e["total_s"] for e in rows if e["world"] == "crowded" and e["method"] == "astar"), None)
        worst = min((r["ratio"] for r in ratios["astar"].values()), default=None)
        found["1"] = {
            "ratios": ratios,
            "min_ratio_astar": worst,
            "min_ratio_astar_w1": min((r["ratio"] for r in ratios["astar-w1"].values()), default=None),
            "crowded_astar_ms": crowded * 1e3 if crowded else None,
            "met": bool(worst and worst >= TARGET_END_TO_END_RATIO and crowded and crowded * 1e3 < TARGET_CROWDED_MS),
        }
    rows = results.get("throughput")
    if rows:
        big_enough = [r for r in rows if r["expansions"] >= 10_000]
        slowest = min(r["expansions_per_s"] for r in big_enough)
        found["2"] = {"min_expansions_per_s": slowest, "met": slowest >= TARGET_EXPANSIONS_PER_S}
    section = results.get("scale")
    if section:
        big = section["big_arena"]["astar"]
        sweep = section["obstacle_sweep"]
        cost_growth = sweep[-1]["ns_per_motion_check"] / sweep[0]["ns_per_motion_check"]
        log_growth = np.log(sweep[-1]["count"]) / np.log(sweep[0]["count"])
        found["3"] = {
            "big_arena_s": big.get("time_s"),
            "big_arena_process_peak_mb": big.get("process_peak_mb"),
            "check_cost_growth_10_to_10000": cost_growth,
            "log_count_growth": float(log_growth),
            "met": bool(
                big.get("status") == "exact"
                and big["time_s"] < TARGET_BIG_ARENA_S
                and big["process_peak_mb"] < TARGET_BIG_ARENA_MB
                and cost_growth <= log_growth
            ),
        }
    section = results.get("ompl")
    if section and section["worlds"] and section["worlds"][0].get("cpp_warm_s"):
        worlds = section["worlds"]
        found["4"] = {
            name: _geometric_mean(w.get(name) for w in worlds)
            for name in ("isolated_vs_cpp_warm", "isolated_vs_cpp_cold", "warm_vs_cpp_warm", "numpy_warm_vs_cpp_warm")
        }
        found["4"]["max_warm_vs_cpp_warm"] = max(w["warm_vs_cpp_warm"] for w in worlds)
        found["4"]["max_isolated_vs_cpp_warm"] = max(w["isolated_vs_cpp_warm"] for w in worlds)
        found["4"]["met_warm"] = found["4"]["max_warm_vs_cpp_warm"] <= TARGET_OMPL_RATIO
        found["4"]["met_isolated"] = found["4"]["max_isolated_vs_cpp_warm"] <= TARGET_OMPL_RATIO
    section = results.get("vamp")
    if section and "worlds" in section:
        found["5"] = {
            row["world"]: {"fastest": row["fastest"]["met"], "shortest": row["shortest"]["met"]}
            for row in section["worlds"]
        }
    section = results.get("checker_scaling")
    if section:
        found["6"] = {key: v["met"] for key, v in section["verdicts"].items()}
    return found


# ------------------------------------------------------------------ report


def _ms(seconds) -> str:
    if seconds is None:
        return "-"
    return f"{seconds * 1e3:.3g} ms" if seconds >= 1e-3 else f"{seconds * 1e6:.3g} us"


def report(results: dict) -> str:
    lines = [
        f"Spherebench perf ({results['environment']['cpu']}, {results['environment']['cores']} cores, "
        f"load {results['environment']['load_average_at_start'][0]:.2f} at start)",
        "",
    ]
    goals = results["targets"]
    rows = results.get("end_to_end")
    if rows:
        lines.append("1. End to end (load + set up + plan), median; alternatives: build + search, best of runs")
        methods = list(dict.fromkeys(r["method"] for r in rows))
        worlds = list(dict.fromkeys(r["world"] for r in rows))
        lines.append("| world | spheres | " + " | ".join(methods) + " | fastest alternative / astar | ... / astar-w1 |")
        lines.append("|" + "---|" * (len(methods) + 4))
        for world in worlds:
            entries = {r["method"]: r for r in rows if r["world"] == world}
            cells = [_ms(entries[m].get("total_s")) if m in entries else "-" for m in methods]
            one = goals["1"]["ratios"]
            lines.append(
                f"| {world} | {next(iter(entries.values()))['obstacles']} | "
                + " | ".join(cells)
                + f" | {one['astar'].get(world, {}).get('ratio', 0):.0f}x"
                f" | {one['astar-w1'].get(world, {}).get('ratio', 0):.0f}x |"
            )
        g = goals["1"]
        lines.append(
            f"Target 1: smallest ratio {g['min_ratio_astar']:.0f}x (astar), {g['min_ratio_astar_w1']:.0f}x "
            f"(astar-w1), goal >= {TARGET_END_TO_END_RATIO:g}x; astar on crowded {g['crowded_astar_ms']:.2f} ms "
            f"(goal < {TARGET_CROWDED_MS:g} ms): {'met' if g['met'] else 'NOT met'}"
        )
        lines.append("")
    rows = results.get("throughput")
    if rows:
        lines.append("2. astar-w1 search throughput (expansions per second, median)")
        lines.append(
            "| world | step | expansions | time | expansions/s | plain heapq + numpy "
            "| reference (heapq + compiled checks) | speed-up |"
        )
        lines.append("|---|---|---|---|---|---|---|---|")
        for r in rows:
            lines.append(
                f"| {r['world']} | {r['step']:g} | {r['expansions']} | {_ms(r['time_s'])} | "
                f"{r['expansions_per_s']:,.0f} | {r['heapq_expansions_per_s']:,.0f} | "
                f"{r['reference_expansions_per_s']:,.0f} | {r['speedup_vs_heapq']:.0f}x |"
            )
        g = goals["2"]
        lines.append(
            f"Target 2: slowest {g['min_expansions_per_s']:,.0f} expansions/s on worlds of >= 10,000 "
            f"expansions (goal >= {TARGET_EXPANSIONS_PER_S:,}): {'met' if g['met'] else 'NOT met'}"
        )
        lines.append("")
    if results.get("paper_searches"):
        from spherebench.benchmarks.perf.sections.astar_suite import paper_search_lines

        lines.extend(paper_search_lines(results["paper_searches"]))
        lines.append("")
    section = results.get("scale")
    if section:
        lines.append("3. Scale (each point a fresh process; memory = peak added by the plan / whole process)")
        for planner, row in section["big_arena"].items():
            lines.append(
                f"big arena (radius 100, 2000 spheres, step 1, a 4.2M-node lattice), {planner}: "
                f"{row.get('status')}, {row.get('expanded')} expansions, {_ms(row.get('time_s'))}, "
                f"+{row.get('memory_mb', 0):.1f} MB / {row.get('process_peak_mb', 0):.0f} MB"
            )
        lines.append("| sweep | R/step | spheres | status | expansions | time | memory added | process peak |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for name in ("step_sweep", "arena_sweep"):
            for r in section[name]:
                lines.append(
                    f"| {name.replace('_', ' ')} | {r['radius_over_step']:g} | {r.get('obstacles', '-')} | "
                    f"{r.get('status')} | {r.get('expanded')} | {_ms(r.get('time_s'))} | "
                    f"{r.get('memory_mb', 0):.1f} MB | {r.get('process_peak_mb', 0):.0f} MB |"
                )
        lines.append(
            "| obstacles (R 100, step 1) | astar: expansions, time | astar-w1: expansions, time, memory added "
            "| ns per motion check | candidates per query | checker set-up |"
        )
        lines.append("|---|---|---|---|---|---|")
        for r in section["obstacle_sweep"]:
            lines.append(
                f"| {r['obstacles']} | {r.get('expanded')}, {_ms(r.get('time_s'))} | {r.get('w1_expanded')}, "
                f"{_ms(r.get('w1_time_s'))}, {r.get('w1_memory_mb') or 0:.1f} MB | "
                f"{r['ns_per_motion_check']:.0f} | {r['candidates_per_query']:.2f} | {_ms(r['checker_setup_s'])} |"
            )
        for method, row in section.get("big_arena_alternatives", {}).items():
            lines.append(
                f"big arena, {method}: "
                f"{row.get('note') or ('build ' + _ms(row.get('build_s')) + ', search ' + _ms(row.get('search_s')))}"
            )
        g = goals["3"]
        lines.append(
            f"Target 3: big arena {_ms(g['big_arena_s'])} (goal < 1 s), process peak "
            f"{g['big_arena_process_peak_mb']:.0f} MB (goal < 1 GB); "
            f"check cost x{g['check_cost_growth_10_to_10000']:.2f} "
            f"from 10 to 10,000 spheres (log growth would be x{g['log_count_growth']:.0f}): "
            f"{'met' if g['met'] else 'NOT met'}"
        )
        lines.append("")
    section = results.get("ompl")
    if section:
        lines.append(
            "4. RRTConnect, time to first solution (median; C++: set-up included; Python: the set-up kept "
            "between runs, as bench runs them, is not)"
        )
        if not section["cpp_harness"]:
            lines.append(f"C++ harness not run: {section['cpp_missing']}")
        lines.append(
            "| world | spheres | Python, as bench runs it | Python, warm process | Python, numpy callbacks (warm) | "
            "C++ warm | C++ first run of a process | bench/C++ warm | warm/C++ warm | bench/C++ first run |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in section["worlds"]:
            ratio = lambda k, r=r: f"{r[k]:.1f}x" if r.get(k) else "-"  # noqa: E731
            lines.append(
                f"| {r['world']} | {r['obstacles']} | {_ms(r['python_isolated_s'])} | {_ms(r['python_warm_s'])} | "
                f"{_ms(r['python_numpy_warm_s'])} | {_ms(r.get('cpp_warm_s'))} | {_ms(r.get('cpp_cold_s'))} | "
                f"{ratio('isolated_vs_cpp_warm')} | {ratio('warm_vs_cpp_warm')} | {ratio('isolated_vs_cpp_cold')} |"
            )
        breakdown = section.get("phases_crowded")
        if breakdown:
            lines.append("")
            lines.append(
                f"Where the time goes (crowded, median of runs; "
                f"{breakdown['fresh']['callbacks']:.0f} validity callbacks per run):"
            )
            lines.append("| phase | fresh forked child | warm process |")
            lines.append("|---|---|---|")
            for name, fresh_s in breakdown["fresh"]["phases_s"].items():
                lines.append(f"| {name} | {_ms(fresh_s)} | {_ms(breakdown['warm']['phases_s'][name])} |")
            lines.append(f"| total | {_ms(breakdown['fresh']['total_s'])} | {_ms(breakdown['warm']['total_s'])} |")
        overhead = section.get("overhead")
        if overhead:
            worlds = list(overhead)
            lines.append("")
            lines.append(
                "Time outside solve() per run, median time_s - solve_time_s in us, set-up kept between runs "
                f"(as bench runs them; limit {section['overhead_limit_s']:g} s); in brackets with a fresh set-up "
                "per run, setup_s included (what every run cost when nothing was kept):"
            )
            lines.append("| planner | " + " | ".join(worlds) + " | target 30 us |")
            lines.append("|---|" + "---|" * len(worlds) + "---|")
            for i, row in enumerate(overhead[worlds[0]]):
                cells = []
                for w in worlds:
                    r = overhead[w][i]
                    us = lambda v: "-" if v is None else f"{v * 1e6:.0f}"  # noqa: E731
                    cells.append(f"{us(r['overhead_s'])} ({us(r['fresh_overhead_s'])})")
                met = all(overhead[w][i]["met"] for w in worlds)
                lines.append(f"| {row['planner']} | " + " | ".join(cells) + f" | {'met' if met else 'NOT met'} |")
        g = goals.get("4")
        if g:
            lines.append(
                f"Target 4 (within {TARGET_OMPL_RATIO:g}x of C++): "
                f"warm process at most {g['max_warm_vs_cpp_warm']:.1f}x "
                f"({'met' if g['met_warm'] else 'NOT met'}); as bench runs it (reused workers) at most "
                f"{g['max_isolated_vs_cpp_warm']:.1f}x of warm C++ ({'met' if g['met_isolated'] else 'NOT met'}), "
                f"{g['isolated_vs_cpp_cold']:.1f}x of C++'s own first run (geometric mean); "
                f"numpy callbacks: {g['numpy_warm_vs_cpp_warm']:.1f}x"
            )
        lines.append("")
    if "vamp" in results:
        lines.extend(vamp_headline.report_lines(results["vamp"]))
    if "checker_scaling" in results:
        lines.extend(checker_scaling.report_lines(results["checker_scaling"]))
    return "\n".join(lines) + "\n"
