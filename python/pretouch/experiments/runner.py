"""The shared trial runner: a pure trial function over (config, seed) pairs, on Dask.

:func:`run_trials` sends every trial that the results table does not hold yet to a Dask
cluster -- a ``distributed.LocalCluster`` on the local cores by default, or an existing
cluster given its scheduler address (``tcp://host:8786``) -- collects the rows as they
finish, with progress lines, and keeps the table as a CSV file rewritten atomically
(:func:`pretouch.runs.atomic_write_text`) at most every ``flush_seconds`` and at the end. An
interrupted run resumes: trials whose ``task_id`` is already in the table are not redone.

The trial function must be importable by the workers (a module-level function) and pure:
``trial(config: dict, seed: int) -> dict`` of scalars (str, int, float, bool), its result a
function of its arguments only, so a trial gives the same row on any worker. The table's
rows are in task order and its columns are ``task_id``, the config's keys, ``seed``, then
the result's keys, so the same tasks give the same file whatever the number of workers and
the order in which they finished. An exception inside a trial is recorded in the ``error``
column (the trial counts as done: it is deterministic, a rerun would fail the same way).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import time
from pathlib import Path
from typing import Callable, Iterable, Sequence

from .. import _checks
from ..progress import Progress
from ..runs import atomic_write_text

__all__ = ["task_id", "read_table", "run_trials", "wilson_interval"]


def task_id(config: dict, seed: int) -> str:
    """A stable id of one trial (12 hex digits of the SHA-1 of its config and seed)."""
    key = json.dumps({"config": config, "seed": int(seed)}, sort_keys=True, allow_nan=False)
    return hashlib.sha1(key.encode()).hexdigest()[:12]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)  # "nan", "inf": CSV has no such values, so keep them readable
    return str(v)


def read_table(path) -> list[dict]:
    """The rows of a results CSV as dicts of strings ([] when the file does not exist)."""
    path = Path(path)
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _write(path: Path, tasks: list, done: dict) -> None:
    columns = ["task_id"]
    for _, config, _ in tasks:
        columns += [k for k in config if k not in columns]
    if "seed" not in columns:
        columns.append("seed")
    for tid, _, _ in tasks:
        if tid in done:
            columns += [k for k in done[tid] if k not in columns]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for tid, _, _ in tasks:
        if tid in done:
            w.writerow({k: done[tid].get(k, "") for k in columns})
    atomic_write_text(path, buf.getvalue())


def _row(tid: str, config: dict, seed: int, result: dict) -> dict:
    row = {"task_id": tid, **{k: _cell(v) for k, v in config.items()}, "seed": str(seed)}
    for k, v in result.items():
        if k in row:
            raise ValueError(f"trial result key {k!r} collides with a config key or task_id/seed")
        row[k] = _cell(v)
    return row


def _guarded(trial: Callable, config: dict, seed: int) -> dict:
    try:
        out = trial(config, seed)
        if not isinstance(out, dict):
            raise TypeError(f"trial must return a dict, got {type(out).__name__}")
        return {**out, "error": ""}
    except Exception as e:  # a worker returns a row, never an exception
        return {"error": f"{type(e).__name__}: {e}"}


def run_trials(trial: Callable[[dict, int], dict], tasks: Iterable[tuple[dict, int]], output, *,
               scheduler: str | None = None, workers: int | None = None, serial: bool = False,
               progress: Callable[[str], None] | None = None, flush_seconds: float = 2.0) -> list[dict]:
    """Runs ``trial(config, seed)`` for every task not yet in ``output`` and writes the table.

    Parameters
    ----------
    trial : callable
        ``(config: dict, seed: int) -> dict`` of scalars; module-level (picklable).
    tasks : iterable of (dict, int)
        JSON-serializable configs with their seeds; duplicates are refused.
    output : path
        The CSV table (its folder is created). Rows already there are kept and their tasks
        skipped.
    scheduler : str, optional
        Address of an existing Dask scheduler; a ``LocalCluster`` is started (and closed)
        otherwise.
    workers : int, optional
        LocalCluster worker processes (one thread each); all cores by default.
    serial : bool
        Run in this process, without Dask (debugging, or where Dask is not installed).
    progress : callable, optional
        Receives progress lines; :class:`pretouch.progress.Progress` (stderr) by default.
    flush_seconds : float
        Longest time between rewrites of the table while trials finish [s].

    Returns
    -------
    list of dict
        The table's rows (strings), in task order.

    Raises
    ------
    ValueError
        A task that is not (dict, int seed), a duplicate task, bad ``workers``.
    ImportError
        Dask (``pip install "dask[distributed]"``) missing and ``serial`` false.
    """
    progress = progress or Progress()
    _checks.non_negative_float("flush_seconds", flush_seconds)
    listed, seen = [], set()
    for i, item in enumerate(tasks):
        if not (isinstance(item, (tuple, list)) and len(item) == 2 and isinstance(item[0], dict)):
            raise ValueError(f"tasks[{i}] must be a (config dict, seed) pair, got {item!r}")
        config, seed = item[0], _checks.seed(f"tasks[{i}] seed", item[1])
        tid = task_id(config, seed)
        if tid in seen:
            raise ValueError(f"tasks[{i}] repeats an earlier task (config {config}, seed {seed})")
        seen.add(tid)
        listed.append((tid, config, seed))
    if workers is not None:
        workers = _checks.positive_int("workers", workers)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    done = {r["task_id"]: r for r in read_table(output) if r.get("task_id") in seen}
    todo = [t for t in listed if t[0] not in done]
    progress(f"{len(listed)} trials, {len(done)} already in {output}, {len(todo)} to run")
    if not todo:
        _write(output, listed, done)
        return [done[t[0]] for t in listed]
    last = time.monotonic()
    t0 = time.monotonic()

    def finished(t, result) -> None:
        nonlocal last
        tid, config, seed = t
        done[tid] = _row(tid, config, seed, result)
        n = len(done)
        if time.monotonic() - last >= flush_seconds:
            _write(output, listed, done)
            last = time.monotonic()
        rate = (n - (len(listed) - len(todo))) / max(time.monotonic() - t0, 1e-9)
        progress(f"trial {n}/{len(listed)} done ({rate:.2f}/s)")

    if serial:
        for t in todo:
            finished(t, _guarded(trial, t[1], t[2]))
    else:
        _run_dask(trial, todo, scheduler, workers, finished)
    _write(output, listed, done)
    return [done[t[0]] for t in listed]


def _run_dask(trial, todo: Sequence, scheduler, workers, finished) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover - depends on the install
        raise ImportError('the trial runner needs Dask: pip install "dask[distributed]" (or pass serial=True)') \
            from None
    cluster = None
    if scheduler is None:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = {client.submit(_guarded, trial, t[1], t[2], key=f"trial-{t[0]}", pure=False): t for t in todo}
        for fut in as_completed(futures):
            finished(futures[fut], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def wilson_interval(successes: int, trials: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default).

    Returns
    -------
    (low, high)
        In [0, 1]; (0, 1) for zero trials.
    """
    if trials < 0 or not 0 <= successes <= trials:
        raise ValueError(f"successes must be in [0, trials] with trials >= 0, got {successes}/{trials}")
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    d = 1 + z * z / trials
    c = (p + z * z / (2 * trials)) / d
    h = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / d
    return max(0.0, c - h), min(1.0, c + h)
