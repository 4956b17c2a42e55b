"""Real RTAB-Map's cost, and where it goes: the new code beside an old commit's, in one run on one machine.
Prints, never asserts.

    git worktree add /tmp/old <commit>          # the code to compare with (optional)
    python bench/rtabmap.py [--old /tmp/old] [--seeds 3] [--building-seeds 1]
                            [--worlds roboticslab,qbot2_room,tb3_office] [--throughput 16]

Each code version runs in a child process of its own that works as a worker does (numba's caches and the world
loaded, one run before timing; then runs one after another in the same process), the versions alternating run
by run. Both use the one RTAB-Map build installed (`mogaslam rtabmap install`); an old commit's code starts its
bridge and tools its own way.

- per world (setup 3: closed loop, Kobuki odometry, noisy, default parameters; `tb3_office` is the world
  `mogaslam world from-map` derives from ../shared/data/real-maps/tb3_office_raw.yaml, built in): wall seconds
  per evaluation, old and new, and the new code's split of them (RunResult.timings: render, scan, bridge I/O,
  RTAB-Map's own time and its largest parts, the global grid, planning, Python) with the wall time per node in
  the first, middle and last tenth of the run;
- setup 1 (rtabmap-reprocess -g2 of a recorded database, and reading what it wrote): wall seconds, old and new;
- the Kinect renderer: milliseconds per frame, old and new;
- throughput: evaluations per minute with 2 worker processes against 1 (the new code).
"""

from __future__ import annotations

import argparse
import json
import os
import selectors
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CLOSED_LOOP = {"mode": "noisy", "odometry": "kobuki"}
SPLIT = [
    ("render", ("render_s",)),
    ("scan", ("scan_s",)),
    ("bridge I/O", ("bridge_encode_s", "bridge_decode_s", "bridge_overhead_s")),
    ("RTAB-Map", ("rtabmap_s",)),
    ("grid update", ("grid_update_s",)),
    ("planning", ("plan_s",)),
    ("python", ("python_s",)),
]
PARTS = ("features", "dictionary", "compression", "local_grid", "proximity", "closure_links", "optimisation")


# --- the child: one code version, driven over stdin/stdout ------------------------------------------------------


def child() -> None:
    """Answer one JSON request per line: {"run": {...simulate kwargs}} or {"render": world}."""
    from slam_runner import simulate

    for line in sys.stdin:
        request = json.loads(line)
        if "run" in request:
            r = simulate({}, backend="rtabmap", **request["run"])
            answer = {"wall_s": r.duration_s, "nodes": r.stats.get("nodes", 0), "timings": getattr(r, "timings", {})}
        else:
            answer = {"ms": render_ms(request["render"])}
        print(json.dumps(answer), flush=True)


def render_ms(world: str) -> float:
    """Median milliseconds of one Kobuki RGB-D frame at 20 poses spread over the world's floor."""
    import numpy as np

    from slam_runner.runs.world_cache import world_and_bank
    from slam_runner.sensors.kinect import render_rgbd
    from slam_runner.sensors.platform import platform

    loaded = world_and_bank(world)[0]
    camera = platform("kobuki").camera
    x0, y0, x1, y1 = loaded.floor_extent
    rng = np.random.default_rng(3)
    poses = [np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-3, 3)]) for _ in range(20)]
    render_rgbd(loaded, camera, poses[0], np.random.default_rng(0))  # compiled or loaded from numba's cache
    times = []
    for k, pose in enumerate(poses):
        started = time.perf_counter()
        render_rgbd(loaded, camera, pose, np.random.default_rng([1, k]))
        times.append((time.perf_counter() - started) * 1000)
    return statistics.median(times)


class Version:
    """A child process running one tree's code."""

    def __init__(self, name: str, tree: Path | None, env: dict[str, str] | None = None) -> None:
        self.name = name
        path = os.pathsep.join([*([str(tree)] if tree else []), os.environ.get("PYTHONPATH", "")])
        environ = {**os.environ, **(env or {}), "PYTHONPATH": path}
        self.process = subprocess.Popen(
            [sys.executable, str(HERE / "rtabmap.py"), "--child"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=environ, cwd=tree or HERE.parent,
        )  # fmt: skip

    def ask(self, request: dict) -> dict:
        self.send(request)
        return self.receive()

    def send(self, request: dict) -> None:
        assert self.process.stdin is not None
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()

    def receive(self) -> dict:
        assert self.process.stdout is not None
        line = self.process.stdout.readline()
        if not line:
            raise RuntimeError(f"the {self.name} child died")
        return json.loads(line)

    def close(self) -> None:
        assert self.process.stdin is not None
        self.process.stdin.close()
        self.process.wait()


# --- the comparisons ---------------------------------------------------------------------------------------------


def closed_loop(versions: list[Version], world: str, seeds: list[int]) -> None:
    for v in versions:  # warm, as a worker is after its first job: numba, the world, the bridge, the tables
        v.ask({"run": {"world": world, "seed": 1000, "time_cap_s": 20, **CLOSED_LOOP}})
    results: dict[str, list[dict]] = {v.name: [] for v in versions}
    for seed in seeds:
        for v in versions:
            results[v.name].append(v.ask({"run": {"world": world, "seed": seed, **CLOSED_LOOP}}))
    print(f"\n{world}: setup 3 (Kobuki odometry, noisy, defaults), seeds {seeds}, one evaluation after another")
    print(f"  {'code':<5} {'wall s (each seed)':<32} {'median':>7} {'nodes':>6} {'s/node':>7}")
    for name, runs in results.items():
        walls = [r["wall_s"] for r in runs]
        nodes, median = statistics.median(r["nodes"] for r in runs), statistics.median(walls)
        each = " ".join(f"{w:.2f}" for w in walls)
        print(f"  {name:<5} {each:<32} {median:>7.2f} {nodes:>6.0f} {median / nodes:>7.3f}")
    if len(results) == 2:
        old, new = (statistics.median(r["wall_s"] for r in runs) for runs in results.values())
        print(f"  old / new: {old / new:.2f}x")
    split(results["new"])


def split(runs: list[dict]) -> None:
    """The new code's wall time, part by part (median over the seeds)."""
    timed = [r for r in runs if r["timings"]]
    if not timed:
        return
    median = {key: statistics.median(r["timings"].get(key, 0.0) for r in timed) for key in timed[0]["timings"]}
    wall = statistics.median(r["wall_s"] for r in timed)
    parts = {label: sum(median.get(k, 0.0) for k in keys) for label, keys in SPLIT}
    parts["result, setup"] = max(0.0, wall - sum(parts.values()))
    print("  new code, where the time goes (median s per evaluation; share of the wall time):")
    print("   " + "  ".join(f"{label} {seconds:.2f} ({seconds / wall:.0%})" for label, seconds in parts.items()))
    print("   RTAB-Map's parts: " + "  ".join(f"{p} {median.get(f'rtabmap_{p}_s', 0.0):.2f}" for p in PARTS))
    floor = median.get("rtabmap_s", 0.0) + median.get("render_s", 0.0)
    print(f"   RTAB-Map's own + render = {floor:.2f} s; wall / that = {wall / floor:.2f}")
    for label, prefix in (("wall", "per_node"), ("RTAB-Map's own", "rtabmap_per_node")):
        tenths = [median.get(f"{prefix}_{t}_tenth_s") for t in ("first", "middle", "last")]
        if None not in tenths:
            first, middle, last = tenths
            print(
                f"   per node, {label}: first tenth {first:.3f} s, middle {middle:.3f} s, last {last:.3f} s "
                f"(last / first {last / first:.2f})"
            )


def replay(versions: list[Version], seeds: list[int]) -> None:
    request = {"world": "roboticslab", "mode": "replay", "odometry": "gazebo"}
    for v in versions:
        v.ask({"run": {**request, "seed": 1000}})  # the recording exists (made once per machine) and warm
    walls: dict[str, list[float]] = {v.name: [] for v in versions}
    for seed in seeds:
        for v in versions:
            walls[v.name].append(v.ask({"run": {**request, "seed": seed}})["wall_s"])
    print("\nsetup 1 (rtabmap-reprocess -g2 of the recording and its output read, roboticslab, Gazebo), wall s:")
    for name, w in walls.items():
        print(f"  {name:<5} {' '.join(f'{x:.2f}' for x in w):<32} median {statistics.median(w):.2f}")


def renderer(versions: list[Version], worlds: list[str]) -> None:
    print("\nKinect renderer (640x480, Kobuki's noisy camera), median ms per frame:")
    for world in worlds:
        row = "  ".join(f"{v.name} {v.ask({'render': world})['ms']:.1f}" for v in versions)
        print(f"  {world:<12} {row}")


def throughput(evaluations: int) -> None:
    """The same evaluations by 1 worker process and by 2 at once (each warm), each worker taking the next one
    when it is done, as workers take jobs from a queue; in the order 1, 2, 2, 1 so that a machine getting
    faster or slower meanwhile weighs on both alike."""
    print(f"\nthroughput, {evaluations} evaluations a round (roboticslab, setup 3, Kobuki), new code:")
    pools = {workers: [Version("new", None) for _ in range(workers)] for workers in (1, 2)}
    for child in pools[1] + pools[2]:
        child.ask({"run": {"world": "roboticslab", "seed": 1000, "time_cap_s": 20, **CLOSED_LOOP}})
    seconds: dict[int, list[float]] = {1: [], 2: []}
    for round_, workers in enumerate((1, 2, 2, 1)):
        jobs = [{"run": {"world": "roboticslab", "seed": s, **CLOSED_LOOP}} for s in range(evaluations)]  # same work
        started, cpu = time.perf_counter(), _cpu_jiffies()
        _take_in_turn(pools[workers], jobs)
        seconds[workers].append(time.perf_counter() - started)
        print(f"  round {round_ + 1}, {workers} worker(s): {seconds[workers][-1]:.1f} s{_stolen_since(cpu)}")
    for child in pools[1] + pools[2]:
        child.close()
    rates = {w: 2 * evaluations / sum(s) * 60 for w, s in seconds.items()}
    ratio = rates[2] / rates[1]
    print(f"  1 worker {rates[1]:.1f}, 2 workers {rates[2]:.1f} evaluations/min: 2 workers / 1 = {ratio:.2f}x")


def _cpu_jiffies() -> list[int]:
    """The machine's CPU time so far by kind (/proc/stat: user nice system idle iowait irq softirq steal)."""
    try:
        return [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    except (OSError, ValueError):
        return []


def _stolen_since(before: list[int]) -> str:
    """The share of this machine's CPU time its host gave to others since `before` (steal), and how busy it was."""
    now = _cpu_jiffies()
    if not before or not now:
        return ""
    delta = [b - a for a, b in zip(before, now, strict=True)]
    total = sum(delta) or 1
    return f" (CPUs busy {1 - (delta[3] + delta[4]) / total:.0%}, stolen by the host {delta[7] / total:.0%})"


def _take_in_turn(children: list[Version], requests: list[dict]) -> None:
    """Each child gets the next request as soon as it answers its last."""
    pending = list(reversed(requests))
    with selectors.DefaultSelector() as selector:
        for c in children:
            if pending:
                c.send(pending.pop())
                selector.register(c.process.stdout, selectors.EVENT_READ, c)
        busy = len(selector.get_map())
        while busy:
            for key, _ in selector.select():
                child = key.data
                child.receive()
                if pending:
                    child.send(pending.pop())
                else:
                    selector.unregister(key.fileobj)
                    busy -= 1


def install_seconds() -> None:
    from slam_runner.backends.rtabmap.locate import require_rtabmap

    stamp = require_rtabmap().prefix / "mogaslam-install.json"
    seconds = json.loads(stamp.read_text()).get("seconds", {}) if stamp.is_file() else {}
    print("install (mogaslam rtabmap install: seconds of each step's last run; make is incremental, so a re-run")
    print("after a change shows a rebuild of what changed, not a full build):")
    for step in ("packages", "rtabmap", "bridge"):
        print(f"  {step:<10} {seconds[step]:>8.1f}" if step in seconds else f"  {step:<10} not recorded")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--old", type=Path, help="a checkout of the code to compare with")
    parser.add_argument("--seeds", type=int, default=3, help="seeds per room and of setup 1 (0: no setup 1)")
    parser.add_argument("--building-seeds", default="1", help="seeds of tb3_office, comma-separated")
    parser.add_argument("--worlds", default="roboticslab,qbot2_room,tb3_office", help="'' for none")
    parser.add_argument("--throughput", type=int, default=16, help="evaluations a round, 1 vs 2 workers (0: skip)")
    args = parser.parse_args()
    if args.child:
        child()
        return
    install_seconds()
    cpu = os.cpu_count()
    print(f"machine: {cpu} cores; load average {os.getloadavg()[0]:.2f} at the start")
    versions = ([Version("old", args.old.resolve())] if args.old else []) + [Version("new", None)]
    worlds = [w for w in args.worlds.split(",") if w]
    renderer(versions, worlds)
    for world in worlds:
        building = [int(s) for s in args.building_seeds.split(",")]
        closed_loop(versions, world, building if world == "tb3_office" else list(range(1, args.seeds + 1)))
    if args.seeds:
        replay(versions, list(range(1, args.seeds + 1)))
    for v in versions:
        v.close()
    if args.throughput:
        throughput(args.throughput)


if __name__ == "__main__":
    main()
