"""WAV (RIFF/WAVE) reading and writing without extra dependencies.

Reads PCM 8/16/24/32-bit, IEEE float 32/64-bit, and WAVE_FORMAT_EXTENSIBLE files with
any number of channels; skips unknown chunks (LIST, fact, ...). Integer samples are
scaled to [-1, 1) unless ``normalize=False``.
"""

from __future__ import annotations

import os
import struct

import numpy as np

_PCM, _FLOAT, _EXTENSIBLE = 1, 3, 0xFFFE


def read_wav(path, normalize: bool = True) -> tuple[int, np.ndarray]:
    """Read a WAV file.

    Parameters
    ----------
    path : str or os.PathLike
    normalize : bool
        Scale integer samples to [-1, 1) (8-bit unsigned is re-centred first).

    Returns
    -------
    rate : int
        Frames per second [Hz].
    data : ndarray, shape (n_frames, n_channels), float64
        Samples (raw integer values as float64 when ``normalize`` is False).

    Raises
    ------
    ValueError
        The file is missing, not RIFF/WAVE, truncated, or in an unsupported encoding.
    """
    try:
        with open(path, "rb") as f:
            blob = f.read()
    except OSError as e:
        raise ValueError(f"path must be a readable WAV file, got {os.fspath(path)!r}: {e.strerror}") from None
    if len(blob) < 12 or blob[:4] != b"RIFF" or blob[8:12] != b"WAVE":
        raise ValueError(f"path must be a RIFF/WAVE file, got {os.fspath(path)!r}")
    fmt = None
    data = None
    pos = 12
    while pos + 8 <= len(blob):
        chunk_id, size = blob[pos:pos + 4], struct.unpack("<I", blob[pos + 4:pos + 8])[0]
        body = blob[pos + 8:pos + 8 + size]
        if chunk_id == b"fmt ":
            if len(body) < 16:
                raise ValueError(f"path has a truncated fmt chunk: {os.fspath(path)!r}")
            tag, channels, rate, _, block_align, bits = struct.unpack("<HHIIHH", body[:16])
            if tag == _EXTENSIBLE and len(body) >= 26:
                tag = struct.unpack("<H", body[24:26])[0]  # first two bytes of SubFormat GUID
            fmt = (tag, channels, rate, block_align, bits)
        elif chunk_id == b"data":
            data = body  # a truncated data chunk keeps the whole frames it has
        pos += 8 + size + (size & 1)  # chunks are padded to even sizes
    if fmt is None or data is None:
        raise ValueError(f"path must hold fmt and data chunks: {os.fspath(path)!r}")
    tag, channels, rate, block_align, bits = fmt
    if channels < 1 or block_align != channels * ((bits + 7) // 8):
        raise ValueError(f"path has an inconsistent fmt chunk ({channels} channels, {bits} bits, "
                         f"block align {block_align}): {os.fspath(path)!r}")
    n_frames = len(data) // block_align
    raw = data[:n_frames * block_align]
    if tag == _PCM and bits == 8:
        x = np.frombuffer(raw, np.uint8).astype(np.float64)
        x = (x - 128.0) / 128.0 if normalize else x
    elif tag == _PCM and bits == 16:
        x = np.frombuffer(raw, "<i2").astype(np.float64)
        x = x / 32768.0 if normalize else x
    elif tag == _PCM and bits == 24:
        b = np.frombuffer(raw, np.uint8).reshape(-1, 3).astype(np.int32)
        v = b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16)
        v = np.where(v >= 1 << 23, v - (1 << 24), v).astype(np.float64)
        x = v / float(1 << 23) if normalize else v
    elif tag == _PCM and bits == 32:
        x = np.frombuffer(raw, "<i4").astype(np.float64)
        x = x / float(1 << 31) if normalize else x
    elif tag == _FLOAT and bits in (32, 64):
        x = np.frombuffer(raw, "<f4" if bits == 32 else "<f8").astype(np.float64)
    else:
        raise ValueError(f"path uses an unsupported WAV encoding (format {tag}, {bits} bits): "
                         f"{os.fspath(path)!r}")
    return int(rate), x.reshape(n_frames, channels)


def write_wav(path, rate: int, data, sample_format: str = "int16") -> None:
    """Write samples in [-1, 1] as a WAV file.

    Parameters
    ----------
    path : str or os.PathLike
    rate : int
        Frames per second [Hz], > 0.
    data : array_like, shape (n_frames,) or (n_frames, n_channels)
        Samples; int16 output clips to [-1, 1).
    sample_format : {"int16", "float32"}
    """
    if not isinstance(rate, (int, np.integer)) or rate <= 0:
        raise ValueError(f"rate must be a positive integer, got {rate!r}")
    x = np.asarray(data, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or x.shape[1] < 1:
        raise ValueError(f"data must have shape (n_frames,) or (n_frames, n_channels), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("data must be finite (no NaN or inf)")
    if sample_format == "int16":
        payload = np.clip(np.round(x * 32768.0), -32768, 32767).astype("<i2").tobytes()
        tag, bits = _PCM, 16
    elif sample_format == "float32":
        payload = x.astype("<f4").tobytes()
        tag, bits = _FLOAT, 32
    else:
        raise ValueError(f"sample_format must be 'int16' or 'float32', got {sample_format!r}")
    channels = x.shape[1]
    block = channels * bits // 8
    header = struct.pack("<4sI4s4sIHHIIHH4sI", b"RIFF", 36 + len(payload), b"WAVE", b"fmt ", 16,
                         tag, channels, int(rate), int(rate) * block, block, bits, b"data",
                         len(payload))
    with open(path, "wb") as f:
        f.write(header + payload + (b"\0" if len(payload) & 1 else b""))
