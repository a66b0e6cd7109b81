"""Fuzz targets (Hypothesis) for the parsers a user feeds directly: the WAV reader, the
scene TOML parser and the command line's arguments.

Why Hypothesis rather than atheris: the parsers are pure Python (the WAV reader, the
scene parser, argparse) over the compiled bindings, so coverage-guided fuzzing of native
code would add little; Hypothesis runs under pytest, needs no instrumented build, shrinks
a failure to a minimal input, and with ``derandomize`` gives the same examples on every
run, so a fuzz failure in ``make test`` is reproducible, not flaky.

Each target starts from the committed corpus (tests/fuzz/corpus) and mutates it. The
property is always the same: the parser returns a valid result or raises its own named
error (WavError, SceneError; SystemExit 0 or 2 for the CLI), never anything else.

Budgets: ``PRETOUCH_FUZZ_EXAMPLES`` examples per target (default 120, about 20 s for all
three in ``make test``); ``make fuzz`` runs 2,000 each with random seeds.
"""

from __future__ import annotations

import contextlib
import io
import os
import shlex
import struct
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

CORPUS = Path(__file__).resolve().parent / "corpus"
EXAMPLES = int(os.environ.get("PRETOUCH_FUZZ_EXAMPLES", "120"))
RANDOM = os.environ.get("PRETOUCH_FUZZ_RANDOM") == "1"

FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=not RANDOM, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                       HealthCheck.data_too_large])

WAV_SEEDS = sorted((CORPUS / "wav").glob("*.wav"))
SCENE_SEEDS = sorted((CORPUS / "scene").glob("*.toml"))
CLI_SEEDS = [line for line in (CORPUS / "cli" / "argv.txt").read_text().splitlines() if line.strip()]


# --- WAV ----------------------------------------------------------------------------------

# Offsets of the header fields in a canonical file (RIFF size, fmt fields, data size).
_FIELDS = {"riff_size": (4, "<I"), "fmt_size": (16, "<I"), "format_tag": (20, "<H"), "channels": (22, "<H"),
           "sample_rate": (24, "<I"), "byte_rate": (28, "<I"), "block_align": (32, "<H"),
           "bits_per_sample": (34, "<H")}
_EDGE = st.sampled_from([0, 1, 2, 3, 7, 8, 12, 16, 24, 32, 64, 0xFFFE, 0xFFFF, 2**31, 2**32 - 1])


@st.composite
def wav_bytes(draw) -> bytes:
    blob = bytearray(draw(st.sampled_from(WAV_SEEDS)).read_bytes())
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["field", "flip", "truncate", "splice"]))
        if kind == "field" and len(blob) >= 36:
            off, code = _FIELDS[draw(st.sampled_from(sorted(_FIELDS)))]
            bits = 8 * struct.calcsize(code)
            value = draw(_EDGE | st.integers(0, 2**bits - 1)) % (2**bits)
            blob[off:off + struct.calcsize(code)] = struct.pack(code, value)
        elif kind == "flip" and blob:
            i = draw(st.integers(0, len(blob) - 1))
            blob[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "truncate":
            del blob[draw(st.integers(0, len(blob))):]
        else:
            i = draw(st.integers(0, len(blob)))
            blob[i:i] = draw(st.binary(max_size=16))
    return bytes(blob)


@FUZZ
@given(blob=wav_bytes())
def test_fuzz_wav_reader(tmp_path_factory, blob):
    from pretouch.errors import WavError
    from pretouch.io import read_wav

    path = tmp_path_factory.mktemp("wav") / "x.wav"
    path.write_bytes(blob)
    try:
        rate, data = read_wav(path)
    except WavError as e:
        event(f"WavError: {str(e).split(' must')[0]}")
        return
    event("read")
    assert isinstance(rate, int) and rate >= 1
    assert data.ndim == 2 and data.shape[1] >= 1 and data.dtype == np.float64
    assert np.all(np.isfinite(data))


# --- Scene files --------------------------------------------------------------------------

_KEYS = ["table", "camera", "robot", "materials", "objects", "kind", "name", "position", "yaw", "mass",
         "size", "radius", "height", "r_bottom", "r_top", "gable_height", "studs", "material", "scale",
         "eye", "target", "shoulder", "center", "base", "friction", "materail", "file", "units_scale"]
_SCALARS = (st.integers(-3, 3) | st.floats(allow_nan=True, allow_infinity=True) | st.booleans()
            | st.sampled_from(["box", "cylinder", "frustum", "gable_box", "brick", "mesh", "coffee_press",
                               "wood", "glass", "kinect", "", "x" * 50])
            | st.sampled_from([1e300, -1e39, 1e-300, 0.05, 0.1, 0.75, 10.0]))
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4)
                       | st.dictionaries(st.sampled_from(_KEYS), inner, max_size=4), max_leaves=12)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return {float("inf"): "inf", float("-inf"): "-inf"}.get(v, "nan" if v != v else repr(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"


@st.composite
def scene_text(draw) -> str:
    lines = draw(st.sampled_from(SCENE_SEEDS)).read_text().splitlines()
    for _ in range(draw(st.integers(0, 4))):
        kind = draw(st.sampled_from(["set", "add", "drop", "garble"]))
        assignments = [i for i, line in enumerate(lines) if " = " in line]
        if kind == "set" and assignments:
            i = draw(st.sampled_from(assignments))
            lines[i] = lines[i].split(" = ")[0] + " = " + _toml_value(draw(_VALUES))
        elif kind == "add":
            at = draw(st.integers(0, len(lines)))
            lines.insert(at, f"{draw(st.sampled_from(_KEYS))} = {_toml_value(draw(_VALUES))}")
        elif kind == "drop" and lines:
            del lines[draw(st.integers(0, len(lines) - 1))]
        elif lines:
            i = draw(st.integers(0, len(lines) - 1))
            lines[i] = draw(st.sampled_from(["[table", "[[objects]]", "[camera]", "[materials.x]", "= 3",
                                             "kind = ", '"', "[robot]\nshoulder = 5"]))
    return "\n".join(lines) + "\n"


@FUZZ
@given(text=scene_text())
def test_fuzz_scene_parser(tmp_path_factory, text):
    from pretouch.errors import SceneError
    from pretouch.world import load_scene

    path = tmp_path_factory.mktemp("scene") / "scene.toml"
    path.write_text(text)
    try:
        scene = load_scene(path)
    except SceneError:
        event("SceneError")
        return
    event("parsed and built")
    # A scene that parses must build and be seen: no error left for later.
    world = scene.build_world()
    assert world.object_count == len(scene.objects)
    pose = scene.camera_pose()
    assert np.all(np.isfinite(pose))


# --- The command line ---------------------------------------------------------------------

_TOKENS = ["read", "demo", "peak-bias", "cosim", "reproduce", "ch3", "calibrate", "--seed", "--output",
           "--out", "--readings", "--workers", "--only", "--fresh", "--preset", "--estimator",
           "--sensing-channel", "--reference-channel", "--board", "--variant", "--avr", "--seconds",
           "--csv", "--kind", "--help", "-h", "-", "0", "1", "-1", "2", "1e23", "4294967296", "nan",
           "thesis", "deployed_usb", "jacobsen", "grandke", "optical", "seashell", "corrected", "simavr",
           "fig37", "{wav}", "{tmp}", "{missing}", "", "\u00e9", "--seed=18446744073709551621"]


@st.composite
def argv(draw) -> list[str]:
    base = shlex.split(draw(st.sampled_from(CLI_SEEDS)))
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["insert", "replace", "drop"]))
        if kind == "insert" or not base:
            base.insert(draw(st.integers(0, len(base))), draw(st.sampled_from(_TOKENS) | st.text(max_size=6)))
        elif kind == "replace":
            base[draw(st.integers(0, len(base) - 1))] = draw(st.sampled_from(_TOKENS))
        else:
            del base[draw(st.integers(0, len(base) - 1))]
    return base


class _Heavy(Exception):
    """A command got past its argument checks into its real work (stubbed out here)."""


def _stub_heavy(monkeypatch):
    """The commands that simulate for seconds or minutes (demo, reproduce, cosim, peak-bias)
    are stubbed at their work function: this target fuzzes the argument handling, and
    `read`, which is quick, runs for real."""
    import pretouch.analysis.peak_bias as peak_bias
    import pretouch.demo as demo
    import pretouch.experiments as experiments
    import pretouch.firmware.cosim as cosim

    def heavy(*args, **kwargs):
        raise _Heavy

    monkeypatch.setattr(demo, "run", heavy)
    monkeypatch.setattr(peak_bias, "report", heavy)
    monkeypatch.setattr(cosim, "run_cosim", heavy)
    real_run_all = experiments.run_all

    def run_all(output, *args, **kwargs):
        # The real checks of seed, readings and only run first (they are what the user
        # typed); the experiments themselves are stubbed.
        monkeypatch.setattr(experiments.runs.RunManifest, "open", heavy)
        return real_run_all(output, *args, **kwargs)

    monkeypatch.setattr(experiments, "run_all", run_all)


def run_cli(args: list[str]) -> int:
    """cli.main's exit code, with SystemExit folded in; output discarded."""
    from pretouch import cli

    sink = io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        try:
            code = cli.main(args)
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
        except _Heavy:
            code = 0
    return code


@FUZZ
@given(args=argv())
def test_fuzz_cli_arguments(tmp_path_factory, monkeypatch, args):
    tmp = tmp_path_factory.mktemp("cli")
    wav = CORPUS / "wav" / "reading_pcm16_stereo.wav"
    # An --output in a missing folder is the CLI's own item (a named error there);
    # here every output path exists.
    subs = {"{wav}": str(wav), "{tmp}": str(tmp / "out"), "{missing}": str(tmp / "missing.wav")}
    args = [subs.get(a, a) for a in args]
    if "--output" in args:
        i = args.index("--output")
        if i + 1 < len(args) and args[i + 1] not in ("-",) and not args[i + 1].startswith(str(tmp)):
            args[i + 1] = str(tmp / "out.csv")
    with monkeypatch.context() as m:
        _stub_heavy(m)
        m.chdir(tmp)
        code = run_cli(args)
    event(f"exit {code}")
    assert code in (0, 2), f"exit code {code} for {args}"
