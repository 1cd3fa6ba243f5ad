#!/usr/bin/env python3
"""A small study from Python: VSEP and NBVP in one room, three seeds each, with the simulation
study's parameters; prints N_V per mission and, if matplotlib is installed, plots it.

    PYTHONPATH=build/python python3 examples/python/study.py [--scene data/scenes/e_x.yaml]

(Unlike `vsep compare` this flies both planners for the config's endurance, not the paired
protocol; it shows the module, not the paper's evaluation.)"""

import argparse
from pathlib import Path

import vsep

ROOT = Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser()
ap.add_argument("--scene", default=str(ROOT / "data" / "scenes" / "e_x.yaml"))
ap.add_argument("--config", default=str(ROOT / "data" / "configs" / "sim.yaml"))
ap.add_argument("--seeds", type=int, default=3)
ap.add_argument("--out", default="study.png")
args = ap.parse_args()

rows = []
for planner in ("vsep", "nbvp"):
    for seed in range(1, args.seeds + 1):
        m = vsep.run_mission(args.scene, planner=planner, seed=seed, config=args.config)
        rows.append((planner, seed, m["nv_mean"], m["nv_per_frame_pct"], m["mission_time_s"]))
        print(f"{planner} seed {seed}: nv_mean {m['nv_mean']:.1f}, "
              f"per frame {m['nv_per_frame_pct']:.2f} %, {m['mission_time_s']:.0f} s", flush=True)

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for i, planner in enumerate(("vsep", "nbvp")):
        v = [r[2] for r in rows if r[0] == planner]
        ax.scatter([i] * len(v), v, label=planner)
    ax.set_xticks([0, 1], ["VSEP", "NBVP"])
    ax.set_ylabel("N_V (views per salient voxel)")
    ax.set_title(Path(args.scene).stem)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print("wrote", args.out)
