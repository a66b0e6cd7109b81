"""Writes the seed corpus of the fuzz targets (committed; rerun only to change it).

    .venv/bin/python tests/fuzz/make_corpus.py

wav/: one small file per encoding the reader supports, plus the header features it must
skip (a LIST chunk, an odd-sized chunk, WAVE_FORMAT_EXTENSIBLE). scene/: the repository's
scenes/ files reduced to their keys, and a few edge cases. cli/: one argv per line.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent / "corpus"


def riff(fmt: bytes, data: bytes, extra: bytes = b"") -> bytes:
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + extra
    body += b"data" + struct.pack("<I", len(data)) + data + (b"\0" if len(data) & 1 else b"")
    return b"RIFF" + struct.pack("<I", len(body)) + body


def fmt(tag, channels, rate, bits, extensible_tag=None) -> bytes:
    block = channels * bits // 8
    base = struct.pack("<HHIIHH", 0xFFFE if extensible_tag else tag, channels, rate, rate * block, block, bits)
    if extensible_tag:
        guid_tail = b"\x00\x00\x00\x00\x10\x00\x80\x00\x00\xaa\x00\x38\x9b\x71"
        base += struct.pack("<HHI", 22, bits, 3) + struct.pack("<H", extensible_tag) + guid_tail
    return base


def main() -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.9, 0.9, (16, 2))
    wav = HERE / "wav"
    wav.mkdir(parents=True, exist_ok=True)
    pcm16 = np.round(x * 32767).astype("<i2").tobytes()
    (wav / "pcm16_stereo.wav").write_bytes(riff(fmt(1, 2, 44100, 16), pcm16))
    (wav / "pcm8_mono.wav").write_bytes(riff(fmt(1, 1, 8000, 8), (np.round(x[:, 0] * 127) + 128).astype(np.uint8).tobytes()))
    v = np.round(x[:, 0] * (2**23 - 1)).astype("<i4")
    (wav / "pcm24_mono.wav").write_bytes(riff(fmt(1, 1, 48000, 24), b"".join(int(s).to_bytes(3, "little", signed=True) for s in v)))
    (wav / "pcm32_stereo.wav").write_bytes(riff(fmt(1, 2, 44100, 32), np.round(x * 2**31 * 0.99).astype("<i4").tobytes()))
    (wav / "float32_stereo.wav").write_bytes(riff(fmt(3, 2, 44100, 32), x.astype("<f4").tobytes()))
    (wav / "float64_mono.wav").write_bytes(riff(fmt(3, 1, 44100, 64), x[:, 0].astype("<f8").tobytes()))
    (wav / "extensible_pcm16.wav").write_bytes(riff(fmt(1, 2, 44100, 16, extensible_tag=1), pcm16))
    (wav / "list_and_odd_chunk.wav").write_bytes(riff(fmt(1, 2, 44100, 16), pcm16,
                                                      extra=b"LIST" + struct.pack("<I", 5) + b"INFOx\0"))
    # Long enough for one reading (2048 frames), for `pretouch read`.
    y = rng.uniform(-0.5, 0.5, (2100, 2))
    (wav / "reading_pcm16_stereo.wav").write_bytes(riff(fmt(1, 2, 44100, 16), np.round(y * 32767).astype("<i2").tobytes()))

    scene = HERE / "scene"
    scene.mkdir(parents=True, exist_ok=True)
    (scene / "minimal.toml").write_text('[[objects]]\nkind = "box"\nsize = [0.1, 0.1, 0.1]\nposition = [0.0, 0.0]\n')
    (scene / "full.toml").write_text(
        '[table]\nheight = 0.75\nsize = [1.2, 0.8]\ncenter = [0.0, 0.0]\nmaterial = "wood"\n\n'
        '[camera]\neye = [-0.75, 0.0, 1.45]\ntarget = [0.0, 0.0, 0.75]\n\n'
        '[robot]\nshoulder = [-0.6, -0.188, 0.95]\n\n'
        '[materials.tinted_glass]\nbase = "glass"\nfriction = 0.45\n\n'
        '[[objects]]\nkind = "coffee_press"\nname = "press"\nposition = [0.05, 0.0]\nyaw = 30.0\n\n'
        '[[objects]]\nkind = "cylinder"\nname = "can"\nradius = 0.03\nheight = 0.12\n'
        'material = "tinted_glass"\nposition = [0.3, 0.2]\n\n'
        '[[objects]]\nkind = "frustum"\nr_bottom = 0.04\nr_top = 0.02\nheight = 0.1\nposition = [-0.3, -0.2]\n\n'
        '[[objects]]\nkind = "brick"\nsize = [0.06, 0.03, 0.02]\nstuds = [4, 2]\nposition = [0.3, -0.2, 0.0]\n')
    (scene / "straight_down.toml").write_text('[camera]\neye = [0.0, 0.0, 1.5]\ntarget = [0.0, 0.0, 0.75]\n')
    (scene / "gable.toml").write_text('[[objects]]\nkind = "gable_box"\nsize = [0.1, 0.07, 0.15]\n'
                                      'gable_height = 0.03\nposition = [0.1, 0.1]\nmass = 0.3\n')

    # Inputs the fuzzers once failed on, kept as seeds.
    (scene / "regression_material_list.toml").write_text(
        '[[objects]]\nmaterial = []\nkind = "gable_box"\nsize = [0.1, 0.07, 0.15]\ngable_height = 0.03\n'
        'position = [0.1, 0.1]\nmass = 0.3\n')

    cli = HERE / "cli"
    cli.mkdir(parents=True, exist_ok=True)
    (cli / "argv.txt").write_text("\n".join([
        "read {wav}",
        "read {wav} --sensing-channel 1 --reference-channel 0 --preset deployed_usb",
        "read {wav} --estimator jacobsen --output -",
        "read {wav} --sensing-channel 0 --reference-channel 0",
        "peak-bias --seed 3",
        "demo --seed 5 --output {tmp}",
        "cosim --board optical --seconds 0.1 --seed 2",
        "reproduce ch3 --readings 2 --seed 1 --only fig37 --output {tmp}",
        "reproduce calibrate",
        "--help",
    ]) + "\n")


if __name__ == "__main__":
    main()
