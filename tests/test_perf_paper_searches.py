"""The speed suite's verdict on the bundled worlds' searches (section 2b of bench perf), on made-up rows."""

from __future__ import annotations

from spherebench.benchmarks.perf.sections.astar_suite import paper_search_lines, paper_search_verdict


def row(world, astar, w1, *shares):
    made = {
        "world": world,
        "obstacles": 1,
        "astar": {"expansions": 10, "expansions_per_s": astar},
        "astar-w1": {"expansions": 20, "expansions_per_s": w1},
        "thetastar": {"expansions": 5, "expansions_per_s": 1.0},
    }
    for name, share in zip(("astar-sc", "thetastar-sc"), shares):
        made[name] = {"shortcut_s": 1e-4, "share_of_search": share}
    return made


def test_the_expansion_target_counts_only_cup_pocket_and_wall_and_both_weights():
    rows = [row("single", 1.0, 1.0, 0.1), row("cup", 3e6, 3.1e6, 0.2), row("pocket", 4e6, 3e6), row("wall", 5e6, 5e6)]
    verdict = paper_search_verdict(rows)
    assert verdict["slowest_expansions_per_s"] == 3e6 and verdict["expansions_met"]
    rows[2]["astar-w1"]["expansions_per_s"] = 2_999_999.0
    assert not paper_search_verdict(rows)["expansions_met"]


def test_the_shortcut_target_is_the_largest_share_on_every_world():
    rows = [row("single", 1.0, 1.0, 0.2, 0.1), row("cup", 3e6, 3e6, 0.05, 0.2)]
    verdict = paper_search_verdict(rows)
    assert verdict["largest_shortcut_share"] == 0.2 and verdict["shortcut_met"]
    rows[0]["thetastar-sc"]["share_of_search"] = 0.21
    verdict = paper_search_verdict(rows)
    assert not verdict["shortcut_met"]
    lines = paper_search_lines({"worlds": rows, **verdict})
    assert "largest shortcut share of its search 0.21 (goal <= 0.20): NOT met" in lines[-1]
    assert lines[3].startswith("| single | 1 | 10 | 1 | 20 | 1 | 1 | 100 us (0.20) | 100 us (0.21) |")
