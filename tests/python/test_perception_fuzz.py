"""Fuzzing the PCD parser: mutated copies of the committed corpus (tests/fuzz/corpus/pcd/)
must give a cloud or a PCDError, never a crash, a hang or another exception.

Hypothesis rather than atheris: it runs inside pytest on any Python (atheris needs a
libFuzzer build of CPython extensions and has no Python 3.13 wheels), shrinks failures to a
minimal file, and with ``derandomize`` runs the same examples in every run, so `make test`
stays deterministic. The C++ parser is reached through ``parse_pcd`` (the bytes never
touch PCL's reader).
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="the fuzz test needs hypothesis (Makefile PIP_PACKAGES)")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from pretouch.errors import PCDError  # noqa: E402
from pretouch.perception import parse_pcd  # noqa: E402

CORPUS_DIR = pathlib.Path(__file__).resolve().parents[1] / "fuzz" / "corpus" / "pcd"
CORPUS = {p.name: p.read_bytes() for p in sorted(CORPUS_DIR.glob("*.pcd"))}

# Header tokens worth swapping in: limits, signs, huge values, other types and formats.
TOKENS = [b"0", b"1", b"-1", b"2000000000", b"18446744073709551616", b"1e9", b"nan", b"inf", b"4", b"8",
          b"3", b"F", b"I", b"U", b"D", b"x", b"rgb", b"rgba", b"ascii", b"binary", b"binary_compressed",
          b"", b"\x00", b"\xff\xfe", b"WIDTH", b"DATA", b"\n", b"POINTS 7"]

mutation = st.one_of(
    st.tuples(st.just("flip"), st.integers(0, 10**6), st.integers(1, 255)),
    st.tuples(st.just("delete"), st.integers(0, 10**6), st.integers(1, 64)),
    st.tuples(st.just("insert"), st.integers(0, 10**6), st.binary(min_size=1, max_size=16)),
    st.tuples(st.just("truncate"), st.integers(0, 10**6), st.just(0)),
    st.tuples(st.just("token"), st.integers(0, 10**6), st.sampled_from(TOKENS)),
    st.tuples(st.just("duplicate_line"), st.integers(0, 10**6), st.just(0)),
)


def mutate(data: bytes, ops) -> bytes:
    b = bytearray(data)
    for kind, pos, arg in ops:
        if not b:
            b = bytearray(b"V")
        i = pos % len(b)
        if kind == "flip":
            b[i] ^= arg
        elif kind == "delete":
            del b[i:i + arg]
        elif kind == "insert":
            b[i:i] = arg
        elif kind == "truncate":
            del b[i:]
        elif kind == "token":
            # Replace one whitespace-separated token of the header with another.
            head_end = b.find(b"DATA")
            head_end = len(b) if head_end < 0 else head_end
            starts = [0] + [k + 1 for k in range(head_end) if b[k] in b" \n"]
            s = starts[pos % len(starts)]
            e = s
            while e < len(b) and b[e] not in b" \n":
                e += 1
            b[s:e] = arg
        else:  # duplicate one header line
            lines = bytes(b).split(b"\n")
            k = pos % max(1, min(len(lines), 11))
            lines.insert(k, lines[k])
            b = bytearray(b"\n".join(lines))
    return bytes(b)


def test_corpus_reads_cleanly():
    assert len(CORPUS) >= 10
    for name, data in CORPUS.items():
        c = parse_pcd(data, name)
        assert np.asarray(c.points).shape[-1] == 3


@settings(max_examples=3000, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(CORPUS)), ops=st.lists(mutation, min_size=1, max_size=4))
def test_mutated_pcd_gives_a_cloud_or_a_pcd_error(name, ops):
    data = mutate(CORPUS[name], ops)
    try:
        c = parse_pcd(data, name)
    except PCDError as e:
        assert str(e).startswith(f"PCD file {name}: ")
        return
    pts = np.asarray(c.points)
    assert pts.shape[-1] == 3 and pts.size == 3 * c.width * c.height
    if c.colors is not None:
        assert c.colors.shape == pts.shape
    assert np.all(np.isfinite(c.sensor_origin))
    assert np.linalg.norm(c.sensor_orientation) == pytest.approx(1.0)
