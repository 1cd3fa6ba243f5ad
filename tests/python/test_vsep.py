"""The Python module `vsep` against the `vsep` command: the same counts, the same saliency
map, the same mission. Run by ctest (python.pytest) with PYTHONPATH=build/python and
VSEP_BIN set to the command; pytest's "no tests collected" (exit code 5) fails it."""

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import vsep

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
VSEP_BIN = os.environ.get("VSEP_BIN", str(ROOT / "build" / "vsep"))
ARENA_MAP = DATA / "maps" / "arena_half.vsepmap"


def cli(*args):
    return subprocess.run([VSEP_BIN, *map(str, args)], check=True, capture_output=True,
                          text=True).stdout


def cli_counts(path):
    """The 'in V^E' column `vsep map` prints, by state."""
    out = cli("map", path)
    counts = {}
    for name, key in [("unknown", "unknown"), ("free", "free"),
                      ("occupied-normal", "occupied_normal"),
                      ("occupied-salient", "occupied_salient"),
                      ("occupied-inhibited", "occupied_inhibited")]:
        counts[key] = int(re.search(r"^\s+" + name + r"\s+(\d+)", out, re.M).group(1))
    stored = {key: re.search(r"^\s+" + name + r"\s+\d+\s+(\d+)", out, re.M)
              for name, key in [("occupied-normal", vsep.STATE_OCCUPIED_NORMAL),
                                ("occupied-salient", vsep.STATE_OCCUPIED_SALIENT),
                                ("occupied-inhibited", vsep.STATE_OCCUPIED_INHIBITED)]}
    return counts, {k: int(v.group(1)) for k, v in stored.items()}


def test_a_map_has_the_counts_vsep_map_prints():
    m = vsep.load_map(ARENA_MAP)
    assert m.resolution == pytest.approx(0.2, abs=1e-12)
    assert m.bounds == ((0.0, 0.0, 0.0), (11.0, 6.0, 2.0))
    in_v_e, stored = cli_counts(ARENA_MAP)
    assert m.counts() == in_v_e
    xyz, states = m.occupied(), m.states()
    assert xyz.shape == (len(states), 3) and xyz.dtype == np.float64
    for state, n in stored.items():
        assert int((states == state).sum()) == n
    # Centres sit on the voxel grid: (k + 0.5) r.
    k = xyz / m.resolution - 0.5
    assert np.abs(k - np.round(k)).max() < 1e-9


def test_save_round_trips(tmp_path):
    m = vsep.load_map(ARENA_MAP)
    m.save(tmp_path / "copy.vsepmap")
    back = vsep.load_map(tmp_path / "copy.vsepmap")
    assert back.counts() == m.counts()
    np.testing.assert_array_equal(back.occupied(), m.occupied())
    np.testing.assert_array_equal(back.states(), m.states())


def write_ppm(path, rgb):
    h, w, _ = rgb.shape
    path.write_bytes(b"P6\n%d %d\n255\n" % (w, h) + rgb.astype(np.uint8).tobytes())


def read_pgm(path):
    data = path.read_bytes()
    magic, w, h, maxval, rest = data.split(maxsplit=4)
    assert magic == b"P5" and maxval == b"255"
    return np.frombuffer(rest, dtype=np.uint8).reshape(int(h), int(w))


@pytest.mark.parametrize("scale", [0.25, 0.5])
def test_saliency_is_what_vsep_saliency_writes(tmp_path, scale):
    rng = np.random.default_rng(3)
    img = np.full((180, 240, 3), 90, np.uint8)
    img += rng.integers(0, 12, img.shape, dtype=np.uint8)  # a lightly textured wall
    img[60:110, 150:200] = (230, 40, 30)                   # a red poster (RGB)
    write_ppm(tmp_path / "in.ppm", img)
    cli("saliency", tmp_path / "in.ppm", "-o", tmp_path / "out.pgm", "--scale", scale)
    s = vsep.saliency(img, scale=scale)
    assert s.shape == (180, 240) and s.dtype == np.uint8
    np.testing.assert_array_equal(s, read_pgm(tmp_path / "out.pgm"))
    assert s[60:110, 150:200].mean() > 10 * max(s[:40, :40].mean(), 1.0)  # the poster


def test_bad_inputs_raise_with_the_message():
    with pytest.raises(RuntimeError, match="cannot open"):
        vsep.load_map("/nonexistent/map.vsepmap")
    with pytest.raises(ValueError, match="H x W x 3"):
        vsep.saliency(np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(ValueError, match="planner"):
        vsep.run_mission(str(DATA / "scenes" / "e_x.yaml"), planner="rrt")
    with pytest.raises(Exception, match="unknown key 'no_such_key'"):
        vsep.run_mission(str(DATA / "scenes" / "e_x.yaml"), config={"planner": {"no_such_key": 1}})


def test_run_mission_is_vsep_run(tmp_path):
    scene = DATA / "scenes" / "e_x.yaml"
    cfg = DATA / "configs" / "sim.yaml"
    cli("run", "--scene", scene, "--config", cfg, "--seed", 2, "--duration", 120,
        "--out", tmp_path / "cli", "--quiet")
    py = vsep.run_mission(str(scene), planner="vsep", seed=2, config=str(cfg),
                          out=str(tmp_path / "py"), duration=120)
    ref = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    wall = {"wall_time_s", "sim_over_wall", "scene_file", "planning_ms", "perception_ms"}
    assert {k: v for k, v in py.items() if k not in wall} == \
        {k: v for k, v in ref.items() if k not in wall}
    assert py["camera_frames"] > 100 and py["nv_mean"] > 0 and py["iterations"] > 3
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == \
        (tmp_path / "cli" / "trajectory.csv").read_bytes()
    # A dict config in the keys of a file, and no outputs kept without `out`.
    import tempfile
    mine = f"vsep_py_{os.getpid()}_"
    before = {p.name for p in Path(tempfile.gettempdir()).iterdir() if p.name.startswith(mine)}
    off = vsep.run_mission(str(scene), seed=2, config={"planner": {"gaze": {"enabled": False}}},
                           duration=20)
    assert off["camera_frames"] > 0
    after = {p.name for p in Path(tempfile.gettempdir()).iterdir() if p.name.startswith(mine)}
    assert after == before


def wall_frames():
    """A camera at (1, 2, 1.2) m looking along +x at a wall 3 m away (x = 4 m): depth 3 m
    everywhere; the optical frame's z is world +x, its x world -y, its y world -z."""
    h, w = 180, 320
    K = np.array([[160.0, 0, 159.5], [0, 160.0, 89.5], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    T[:3, 3] = (1.0, 2.0, 1.2)
    rgb = np.full((h, w, 3), 120, np.uint8)
    depth = np.full((h, w), 3.0, np.float32)
    patch = np.zeros((h, w), np.uint8)
    patch[60:100, 100:140] = 255  # one's own attention model: this patch is salient
    return rgb, depth, K, T, patch


@pytest.mark.parametrize("own_saliency", [False, True])
def test_the_engine_maps_the_wall_and_plans(own_saliency):
    rgb, depth, K, T, patch = wall_frames()
    eng = vsep.Engine(None, bounds=((0, 0, 0), (6, 4, 2.5)))
    for i in range(3):
        r = eng.integrate(rgb, depth, K, T, 0.25 * i,
                          saliency=patch if own_saliency else np.zeros_like(patch))
        assert r["ok"], r
    m = eng.map()
    xyz, states = m.occupied(), m.states()
    assert len(xyz) > 100
    # The wall's surface voxels: the cell that holds x = 4 m (centre 4.1 m at r = 0.2).
    np.testing.assert_allclose(xyz[:, 0], 4.1, atol=1e-9)
    salient = xyz[states == vsep.STATE_OCCUPIED_SALIENT]
    if own_saliency:
        # The patch's pixels (columns 100-139, rows 60-99) seen at 3 m: y in 2.45-3.2 m,
        # z in 1.2-1.95 m (x_c = (u - cx) / fx * z, world y = 2 - x_c, z = 1.2 - y_c).
        assert len(salient) >= 9
        assert salient[:, 1].min() >= 2.45 - 0.2 and salient[:, 1].max() <= 3.2 + 0.2
        assert salient[:, 2].min() >= 1.2 - 0.2 and salient[:, 2].max() <= 1.95 + 0.2
    else:
        assert len(salient) == 0
    p = eng.plan((1.0, 2.0, 1.2, 0.0), 1.0, deadline_ms=200)
    assert p["status"] == "path found" and p["phase"] == "exploration"
    assert p["path"].shape[1] == 4 and len(p["path"]) >= 2
    np.testing.assert_allclose(p["path"][0], (1.0, 2.0, 1.2, 0.0))
    # Every waypoint in the known free space in front of the wall.
    assert (p["path"][:, 0] < 4.0).all()


def test_the_engine_rejects_bad_arrays_and_configs():
    rgb, depth, K, T, patch = wall_frames()
    eng = vsep.Engine(None, bounds=((0, 0, 0), (6, 4, 2.5)))
    with pytest.raises(ValueError, match="depth"):
        eng.integrate(rgb, depth[:10], K, T, 0.0)
    with pytest.raises(ValueError, match="T_W_C"):
        eng.integrate(rgb, depth, K, T[:3], 0.0)
    with pytest.raises(ValueError, match="saliency"):
        eng.integrate(rgb, depth, K, T, 0.0, saliency=patch[:, :5])
    with pytest.raises(ValueError, match="state"):
        eng.plan((1.0, 2.0), 0.0)
    with pytest.raises(Exception, match="bounds"):
        vsep.Engine(None, bounds=((0, 0, 0), (0, 0, 0)))
    with pytest.raises(Exception, match="unknown key"):
        vsep.Engine({"map": {"voxel": 1}}, bounds=((0, 0, 0), (6, 4, 2.5)))


def test_the_gil_is_released_while_a_mission_flies():
    """Python threads keep running while C++ flies a mission (not serialised behind it)."""
    import threading
    import time
    done = threading.Event()
    ticks = []

    def fly():
        vsep.run_mission(str(DATA / "scenes" / "e_x.yaml"), seed=1, duration=30)
        done.set()

    t = threading.Thread(target=fly)
    start = time.monotonic()
    t.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.01)
    t.join()
    elapsed = time.monotonic() - start
    assert elapsed > 0.5  # the mission took long enough for the check to mean something
    # Holding the GIL for the mission would leave one or two ticks; released, ~100 per second.
    assert len(ticks) > 20 * elapsed, (len(ticks), elapsed)
