"""The shared trial runner: the same table whatever the workers, resumption, bad input."""

import sys

import numpy as np
import pytest

from pretouch.experiments import runner
from pretouch.experiments.runner import code_fingerprint, read_table, run_trials, task_id, wilson_interval


def noisy_trial(config, seed):
    """A pure trial: its row depends on (config, seed) only."""
    rng = np.random.default_rng(seed)
    if config.get("fail"):
        raise RuntimeError("this configuration fails")
    return {"value": float(rng.normal(config["mu"], 1.0)), "draws": int(rng.integers(0, 100))}


TASKS = [({"mu": mu}, s) for mu in (0.0, 5.0) for s in range(6)]


def _quiet(_line):
    pass


def test_same_table_serial_and_one_or_two_dask_workers(tmp_path):
    pytest.importorskip("distributed")
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import the tests
    serial = tmp_path / "serial.csv"
    run_trials(noisy_trial, TASKS, serial, serial=True, progress=_quiet)
    one = tmp_path / "one.csv"
    run_trials(noisy_trial, TASKS, one, workers=1, progress=_quiet)
    two = tmp_path / "two.csv"
    run_trials(noisy_trial, TASKS, two, workers=2, progress=_quiet)
    assert one.read_bytes() == two.read_bytes() == serial.read_bytes()
    rows = read_table(two)
    assert [r["task_id"] for r in rows] == [task_id(c, s) for c, s in TASKS]  # task order, not finish order
    expected = np.random.default_rng(3).normal(5.0, 1.0)
    assert float(rows[9]["value"]) == expected and rows[9]["seed"] == "3"


def test_resume_skips_finished_trials(tmp_path):
    out = tmp_path / "t.csv"
    run_trials(noisy_trial, TASKS[:4], out, serial=True, progress=_quiet)
    # Mark a finished row: a rerun that redid it would overwrite the mark.
    text = out.read_text().splitlines()
    head = text[0].split(",")
    cells = text[1].split(",")
    cells[head.index("value")] = "MARK"
    out.write_text("\n".join([text[0], ",".join(cells), *text[2:]]) + "\n")
    calls = []

    def counting(config, seed):
        calls.append(seed)
        return noisy_trial(config, seed)

    rows = run_trials(counting, TASKS, out, serial=True, progress=_quiet)
    assert len(calls) == len(TASKS) - 4
    assert rows[0]["value"] == "MARK" and len(rows) == len(TASKS)
    assert len(read_table(out)) == len(TASKS)
    calls.clear()
    run_trials(counting, TASKS, out, serial=True, progress=_quiet)
    assert calls == []


def test_rows_from_other_code_are_run_again_and_other_tasks_kept(tmp_path):
    out = tmp_path / "t.csv"
    run_trials(noisy_trial, TASKS, out, serial=True, progress=_quiet)
    rows = read_table(out)
    assert {r["code"] for r in rows} == {code_fingerprint()} and len(code_fingerprint()) == 12
    # Two rows as an earlier version (or one without the column) left them, marked.
    text = out.read_text().splitlines()
    head = text[0].split(",")
    for line in (1, 2):
        cells = text[line].split(",")
        cells[head.index("value")] = "OLD"
        cells[head.index("code")] = "0" * 12 if line == 1 else ""
        text[line] = ",".join(cells)
    out.write_text("\n".join(text) + "\n")
    calls, lines = [], []

    def counting(config, seed):
        calls.append(seed)
        return noisy_trial(config, seed)

    rows = run_trials(counting, TASKS, out, serial=True, progress=lines.append)
    assert len(calls) == 2 and all(r["value"] != "OLD" for r in rows)
    assert "2 from other code, run again" in lines[0]
    # A smaller run into the same table keeps the other tasks' rows, after its own.
    before = read_table(out)
    again = run_trials(counting, TASKS[:3], out, serial=True, progress=_quiet)
    assert len(calls) == 2 and len(again) == 3
    after = read_table(out)
    assert [r["task_id"] for r in after] == [r["task_id"] for r in before] and after == before


def test_a_failing_trial_is_a_row_not_an_exception(tmp_path):
    rows = run_trials(noisy_trial, [({"mu": 0.0, "fail": True}, 1), ({"mu": 0.0}, 2)], tmp_path / "f.csv",
                      serial=True, progress=_quiet)
    assert rows[0]["error"] == "RuntimeError: this configuration fails"
    assert rows[1]["error"] == "" and rows[1]["value"] != ""


@pytest.mark.parametrize("tasks, match", [
    ([({"mu": 0.0}, 1), ({"mu": 0.0}, 1)], "repeats"),
    ([("mu", 1)], r"tasks\[0\] must be"),
    ([({"mu": 0.0}, -1)], "seed"),
])
def test_bad_tasks_are_refused_by_name(tmp_path, tasks, match):
    with pytest.raises(ValueError, match=match):
        run_trials(noisy_trial, tasks, tmp_path / "x.csv", serial=True, progress=_quiet)


def test_bad_workers(tmp_path):
    with pytest.raises(ValueError, match="workers"):
        run_trials(noisy_trial, TASKS, tmp_path / "x.csv", workers=0, progress=_quiet)


def test_task_id_is_stable_and_order_free():
    assert task_id({"a": 1, "b": "x"}, 3) == task_id({"b": "x", "a": 1}, 3)
    assert task_id({"a": 1}, 3) != task_id({"a": 1}, 4)


def test_wilson_interval_against_closed_form_and_scipy():
    scipy_stats = pytest.importorskip("scipy.stats")
    lo, hi = wilson_interval(9, 10)
    r = scipy_stats.binomtest(9, 10).proportion_ci(confidence_level=0.95, method="wilson")
    assert lo == pytest.approx(r.low, abs=1e-12) and hi == pytest.approx(r.high, abs=1e-12)
    lo, hi = wilson_interval(12, 12)
    assert hi == 1.0 and lo == pytest.approx(12 / (12 + 1.959963984540054 ** 2))  # p = 1: n / (n + z^2)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(3, 2)
    assert runner.wilson_interval(5, 10)[0] < 0.5 < runner.wilson_interval(5, 10)[1]
