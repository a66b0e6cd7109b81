"""Diagnostics of Table 5.1's framework trials (docs/framework.md): why the stopping rule
does not fire, and what the executed grasps collide with.

- :func:`stopping_needs`: for every stability evaluation of a trial, the fewest pretouch
  hit cells each finger's contact area needs to reach s_t
  (:func:`pretouch.framework.stopping.hits_needed` on the k nearest cloud cells the loop
  judged);
- :func:`collision_report`: for a trial whose grasp collided, the gripper box and the part
  of the object it enters, how far before the grasp pose (the approach from the pregrasp
  pose), and what the trial's final map held in the overlap (occupied, free or unknown
  cells);
- :func:`candidate_outcomes`: what every reachable candidate the trial's planner returned
  would have done had it been executed (the world's grasp evaluator, which the loop never
  asks before it executes): how much any choice among the candidates could gain.

``python -m pretouch.experiments.ch5_diagnose stopping|collisions|candidates --object KIND --seeds A:B
[--preset thesis|deployed]`` prints one line per trial and a summary. These replay trials
in-process (about 1.5 s each); they read the loop's map by wrapping
:func:`pretouch.mapping.pipeline.build_map` for the trial's duration.
"""

from __future__ import annotations

import contextlib
from collections import Counter

import numpy as np

from ..framework import FrameworkParams, SimulatedRobot, run_framework
from ..framework import loop as _loop
from ..framework.stopping import hits_needed
from ..world import Gripper, library_object
from .ch5 import OBJECTS, trial_scene

__all__ = ["stopping_needs", "collision_report", "candidate_outcomes", "main"]


@contextlib.contextmanager
def _spying(owner, name: str, keep):
    """Wraps ``owner.name`` for the block: every call's result goes to ``keep`` and is
    returned unchanged (the loop looks its helpers up on their modules at each call)."""
    real = getattr(owner, name)

    def wrapped(*args, **kwargs):
        result = real(*args, **kwargs)
        keep(result)
        return result

    setattr(owner, name, wrapped)
    try:
        yield
    finally:
        setattr(owner, name, real)


def _capture_map(store: dict):
    """``store["map"]``: the trial's map, which the loop updates in place with its probes."""
    return _spying(_loop, "build_map", lambda built: store.__setitem__("map", built.map))


def stopping_needs(kind: str, seed: int, preset: str = "thesis") -> dict:
    """One framework trial of Table 5.1 (object ``kind``, trial ``seed``) and, per
    stability evaluation, the hit cells each finger needs.

    Returns
    -------
    dict
        ``termination``, ``outcome``, ``probes`` and ``needs``: a list of
        (round, rank, need_left, need_right, s_l, s_r), each need an int or None (not
        reachable even with every cell hit), s_l and s_r the loop's eq. 5.3 values.
    """
    from scipy.spatial import cKDTree

    params = FrameworkParams.preset(preset)
    state: dict = {"needs": []}

    def observer(stage, **a):
        if stage == "cloud":
            state["tree"], state["p"] = cKDTree(a["points"]), np.asarray(a["probabilities"], float)
        elif stage == "stability":
            need = []
            for side in ("left_points", "right_points"):
                _, idx = state["tree"].query(a[side])
                need.append(hits_needed(state["p"][idx], params.stability.threshold, params.map))
            state["needs"].append((a["round"], a["rank"], need[0], need[1], float(a["s_l"]), float(a["s_r"])))

    trace = run_framework(SimulatedRobot(trial_scene(kind, seed), target=0, seed=seed, sensor=preset), params,
                          observer=observer)
    return {"termination": trace.termination, "outcome": trace.outcome, "probes": trace.probes,
            "needs": state["needs"]}


def collision_report(kind: str, seed: int, preset: str = "thesis") -> dict:
    """One framework trial; when its grasp collided, what with and what the map held there.

    Returns
    -------
    dict
        ``termination``, ``outcome``, ``probes``, ``family`` (the executed grasp's) and,
        for a collision: ``box`` (palm, left_finger, right_finger), ``part`` (the
        object's part, or "table" / another object's index), ``before`` (how far before
        the grasp pose along the approach [m]; 0 at the grasp pose) and ``overlap``: the
        map cells where that box at the grasp pose is inside the part (its convex hull,
        sampled every 1 mm), counted as the final map held them: occupied (p > 0.5),
        free (observed, p < 0.5) or unknown.
    """
    from scipy.spatial import Delaunay

    params = FrameworkParams.preset(preset)
    store: dict = {}

    def observer(stage, **a):
        if stage == "execute":
            store["exec"] = a

    robot = SimulatedRobot(trial_scene(kind, seed), target=0, seed=seed, sensor=preset)
    with _capture_map(store):
        trace = run_framework(robot, params, observer=observer)
    ex = [e for e in trace.events if e["kind"] == "execute"]
    out = {"termination": trace.termination, "outcome": trace.outcome, "probes": trace.probes,
           "family": ex[-1]["grasp"]["family"] if ex else ""}
    if trace.outcome != "collision":
        return out
    gripper = Gripper()
    wrist = np.asarray(store["exec"]["wrist"], float)
    opening = min(float(store["exec"]["opening"]), gripper.max_opening)
    backs = np.linspace(params.planner.pregrasp_distance, 0.0, 101)  # 1 mm steps, as world.grasp's sweep
    poses = np.array([_shifted(wrist, -b) for b in backs])
    hit = gripper.first_collision(robot.world, poses, opening)
    if hit is None:
        return {**out, "box": "", "part": "", "before": float("nan"), "overlap": {}}
    i, box, obj, part = hit
    name = library_object(kind).parts[part].name if obj == 0 else ("table" if obj < 0 else f"object {obj}")
    overlap = {}
    if obj >= 0:
        res = store["map"].resolution
        # The box at the grasp pose (the deepest the approach would go), sampled every 1 mm.
        _, bpose, half = next(b for b in gripper.boxes(wrist, opening) if b[0] == box)
        bpose, half = np.asarray(bpose, float), np.asarray(half, float)
        grid = [np.arange(-h, h + 1e-12, 0.001) for h in half]
        local = np.stack(np.meshgrid(*grid, indexing="ij"), -1).reshape(-1, 3)
        pts = local @ bpose[:3, :3].T + bpose[:3, 3]
        verts = np.asarray(robot.world.world_mesh(obj, part)[0], float)
        pts = pts[Delaunay(verts).find_simplex(pts) >= 0]
        cells = np.unique(np.floor(pts / res).astype(np.int64), axis=0)
        p = np.asarray(store["map"].probability((cells + 0.5) * res, unknown=0.5), float)
        known = p != 0.5
        overlap = {"occupied": int(np.sum(p > 0.5)), "free": int(np.sum(known & (p < 0.5))),
                   "unknown": int(np.sum(~known))}
    return {**out, "box": box, "part": name, "before": float(backs[i]), "overlap": overlap}


def _capture_plans(plans: list):
    """Appends every plan of the trial to ``plans``."""
    return _spying(_loop.grasping, "plan_grasps", plans.append)


def candidate_outcomes(kind: str, seed: int, preset: str = "thesis", condition: str = "framework") -> dict:
    """One Table 5.1 trial, and the true outcome of every reachable candidate of every plan.

    A candidate is reachable as the loop counts it (its grasp and pregrasp poses within the
    arm's reach, docs/decisions.md F16). Each is executed with the trial's
    :meth:`SimulatedRobot.execute`, which evaluates the grasp on the true world
    (:func:`pretouch.world.grasp`) and changes nothing in it.

    Returns
    -------
    dict
        ``termination``, ``outcome``, ``probes`` and ``rounds``: per plan (in the loop's
        order, F14's replans included), a Counter of (outcome, part under the left pad)
        over its reachable candidates.
    """
    params = FrameworkParams.preset(preset, condition)
    robot = SimulatedRobot(trial_scene(kind, seed), target=0, seed=seed, sensor=preset)
    plans: list = []
    with _capture_plans(plans):
        trace = run_framework(robot, params)
    rounds = []
    for plan in plans:
        tally: Counter = Counter()
        for g in plan.grasps:
            if not _loop._reachable(g, robot.reach, params.reach_pregrasp):
                continue
            r = robot.execute(g)  # the robot's own evaluation; it moves nothing
            tally[(r.outcome, r.held[0])] += 1
        rounds.append(tally)
    return {"termination": trace.termination, "outcome": trace.outcome, "probes": trace.probes, "rounds": rounds}


def _shifted(wrist: np.ndarray, along_approach: float) -> np.ndarray:
    w = wrist.copy()
    w[:3, 3] += along_approach * wrist[:3, 0]
    return w


def main(argv=None) -> int:
    """``python -m pretouch.experiments.ch5_diagnose stopping|collisions|candidates --object KIND
    --seeds A:B [--preset thesis|deployed]``."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m pretouch.experiments.ch5_diagnose", description=__doc__.split("\n")[0])
    ap.add_argument("what", choices=("stopping", "collisions", "candidates"))
    ap.add_argument("--object", default=OBJECTS["coffee press"], help="a library kind (default: Table 5.1's press)")
    ap.add_argument("--seeds", default="0:8", help="A:B, the trial seeds A..B-1 of Table 5.1")
    ap.add_argument("--preset", choices=("thesis", "deployed"), default="thesis")
    args = ap.parse_args(argv)
    try:
        a, b = (int(v) for v in args.seeds.split(":"))
    except ValueError:
        ap.error(f"--seeds must be A:B, got {args.seeds!r}")
    if not 0 <= a < b:
        ap.error(f"--seeds must be A:B with 0 <= A < B, got {args.seeds!r}")
    if args.what == "stopping":
        worse, first = [], []
        for seed in range(a, b):
            r = stopping_needs(args.object, seed, args.preset)
            w = [max(99 if n is None else n for n in (nl, nr)) for _, _, nl, nr, _, _ in r["needs"]]
            worse += w
            if w:
                first.append(w[0])
            print(f"seed {seed}: {r['termination']} {r['outcome']} probes {r['probes']}; evaluations {len(w)}, "
                  f"the less certain finger needs: first plan {w[0] if w else '-'}, fewest {min(w) if w else '-'}",
                  flush=True)
        if worse:
            q = np.percentile(worse, [25, 50, 75])
            print(f"{len(worse)} evaluations: the less certain finger needs median {q[1]:g} hit cells "
                  f"(quartiles {q[0]:g}-{q[2]:g}, fewest {min(worse)}), first plans median {np.median(first):g}; "
                  f"within one hit of stable: {sum(v <= 1 for v in worse)}")
    elif args.what == "candidates":
        first, any_success = Counter(), 0
        for seed in range(a, b):
            r = candidate_outcomes(args.object, seed, args.preset)
            ok = any(o == "success" for t in r["rounds"] for o, _ in t)
            any_success += ok
            first.update(r["rounds"][0] if r["rounds"] else {})
            plan0 = (", ".join(f"{o} ({p or '-'}) {n}" for (o, p), n in r["rounds"][0].most_common())
                     if r["rounds"] else "no plan")
            print(f"seed {seed}: {r['termination']} {r['outcome']} probes {r['probes']}; plans {len(r['rounds'])}, "
                  f"a candidate that holds: {'yes' if ok else 'no'}; first plan: {plan0}", flush=True)
        tally = ", ".join(f"{o} ({p or '-'}) {n}" for (o, p), n in first.most_common())
        print(f"{any_success} of {b - a} trials had a reachable candidate that holds in some plan; "
              f"first plans' reachable candidates: {tally}")
    else:
        tally = Counter()
        for seed in range(a, b):
            r = collision_report(args.object, seed, args.preset)
            line = f"seed {seed}: {r['termination']} {r['outcome']} probes {r['probes']} {r['family']}"
            if r["outcome"] == "collision":
                line += f" | {r['box']} enters the {r['part']} {r['before']:.3f} m before the grasp pose | map: {r['overlap']}"
                tally[(r["family"], r["box"], r["part"], "grasp pose" if r["before"] == 0 else "approach")] += 1
            print(line, flush=True)
        for k, v in tally.most_common():
            print(v, "x", " / ".join(k))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
