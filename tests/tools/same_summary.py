#!/usr/bin/env python3
"""Exits 0 when two summary.json files of `vsep compare` are equal except in their wall-clock
fields (planning_ms, perception_ms, sim_over_wall, wall_time_s, and the summaries of the
planning times); else prints where they differ and exits 1.
Usage: same_summary.py A/summary.json B/summary.json"""
import json
import sys

WALL_CLOCK = {"planning_ms", "perception_ms", "sim_over_wall", "wall_time_s",
              "planning_ms.mean", "planning_ms.p95", "planning_ms.max"}


def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in WALL_CLOCK}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = (strip(json.load(open(f))) for f in sys.argv[1:])
    if a == b:
        print(f"equal except wall-clock fields: {len(a['runs'])} runs, "
              f"{len(a['entries'])} entries")
        return 0
    for k in sorted(set(a) | set(b)):
        if a.get(k) != b.get(k):
            print(f"differs in {k}:\n  {json.dumps(a.get(k))[:400]}\n  {json.dumps(b.get(k))[:400]}")
    return 1


if __name__ == "__main__":
    sys.exit(main())
