"""The shared trial runner: a pure trial function over (config, seed) pairs, on Dask.

:func:`run_trials` sends every trial that the results table does not hold yet to a Dask
cluster -- a ``distributed.LocalCluster`` on the local cores by default, or an existing
cluster given its scheduler address (``tcp://host:8786``) -- collects the rows as they
finish, with progress lines, and keeps the table as a CSV file rewritten atomically
(:func:`pretouch.runs.atomic_write_text`) at most every ``flush_seconds`` and at the end. An
interrupted run resumes: trials whose ``task_id`` is already in the table are not redone,
provided the row was written by this code. Each row's ``code`` column is
:func:`code_fingerprint` (a hash of the installed package's Python files and compiled
core); a row from other code (an earlier version, an edited tree) is run again, so a resumed
table never mixes results of two versions. Rows of tasks not in the current run are kept,
after the run's own.

The trial function must be importable by the workers (a module-level function) and pure:
``trial(config: dict, seed: int) -> dict`` of scalars (str, int, float, bool), its result a
function of its arguments only, so a trial gives the same row on any worker. The table's
rows are in task order and its columns are ``task_id``, the config's keys, ``seed``, then
the result's keys and ``code``, so the same tasks give the same file whatever the number of
workers and the order in which they finished. An exception inside a trial is recorded in the ``error``
column (the trial counts as done: it is deterministic, a rerun would fail the same way).
"""

from __future__ import annotations

import csv
import functools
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

__all__ = ["task_id", "code_fingerprint", "read_table", "run_trials", "wilson_interval"]


def task_id(config: dict, seed: int) -> str:
    """A stable id of one trial (12 hex digits of the SHA-1 of its config and seed)."""
    key = json.dumps({"config": config, "seed": int(seed)}, sort_keys=True, allow_nan=False)
    return hashlib.sha1(key.encode()).hexdigest()[:12]


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """12 hex digits of the SHA-1 of the installed ``pretouch`` package: every ``.py`` file
    (by its path in the package, then its bytes) and the compiled ``_core`` extension. Any
    change to the code that computes a trial changes it (so does an edited comment: a
    rerun then redoes the trials, which is safe). It is this process's install: the
    workers of a remote cluster must run the same one."""
    import importlib.util

    import pretouch

    root = Path(pretouch.__file__).resolve().parent
    h = hashlib.sha1()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode() + b"\0")
        h.update(f.read_bytes())
    spec = importlib.util.find_spec("pretouch._core")
    if spec is not None and spec.origin:
        h.update(Path(spec.origin).read_bytes())
    return h.hexdigest()[:12]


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


def _write(path: Path, tasks: list, done: dict, kept: Sequence[dict] = ()) -> None:
    """The table: the run's finished tasks in task order, then ``kept`` (rows of other tasks
    the file held, in their order)."""
    columns = ["task_id"]
    for _, config, _ in tasks:
        columns += [k for k in config if k not in columns]
    if "seed" not in columns:
        columns.append("seed")
    rows = [done[tid] for tid, _, _ in tasks if tid in done] + list(kept)
    for r in rows:
        columns += [k for k in r if k not in columns]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in columns})
    atomic_write_text(path, buf.getvalue())


def _row(tid: str, config: dict, seed: int, result: dict) -> dict:
    row = {"task_id": tid, **{k: _cell(v) for k, v in config.items()}, "seed": str(seed)}
    for k, v in result.items():
        if k in row or k == "code":
            raise ValueError(f"trial result key {k!r} collides with a config key or task_id/seed/code")
        row[k] = _cell(v)
    row["code"] = code_fingerprint()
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
        The CSV table (its folder is created). Rows already there are kept; their tasks are
        skipped when the row's ``code`` is this install's (:func:`code_fingerprint`) and run
        again otherwise.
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
    code = code_fingerprint()
    table = read_table(output)
    kept = [r for r in table if r.get("task_id") not in seen]  # other runs' tasks: not ours to drop
    done = {r["task_id"]: r for r in table if r.get("task_id") in seen and r.get("code") == code}
    stale = sum(1 for r in table if r.get("task_id") in seen and r.get("code") != code)
    todo = [t for t in listed if t[0] not in done]
    progress(f"{len(listed)} trials, {len(done)} already in {output}"
             + (f" ({stale} from other code, run again)" if stale else "") + f", {len(todo)} to run")
    if not todo:
        _write(output, listed, done, kept)
        return [done[t[0]] for t in listed]
    last = time.monotonic()
    t0 = time.monotonic()

    def finished(t, result) -> None:
        nonlocal last
        tid, config, seed = t
        done[tid] = _row(tid, config, seed, result)
        n = len(done)
        if time.monotonic() - last >= flush_seconds:
            _write(output, listed, done, kept)
            last = time.monotonic()
        rate = (n - (len(listed) - len(todo))) / max(time.monotonic() - t0, 1e-9)
        progress(f"trial {n}/{len(listed)} done ({rate:.2f}/s)")

    if serial:
        for t in todo:
            finished(t, _guarded(trial, t[1], t[2]))
    else:
        _run_dask(trial, todo, scheduler, workers, finished)
    _write(output, listed, done, kept)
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
