"""WAV (RIFF/WAVE) reading and writing without extra dependencies.

Reads PCM 8/16/24/32-bit, IEEE float 32/64-bit, and WAVE_FORMAT_EXTENSIBLE files with
any number of channels; skips unknown chunks (LIST, fact, ...). Integer samples are
scaled to [-1, 1) unless ``normalize=False``. Every malformed file is a
:class:`~pretouch.errors.WavError` naming the header field at fault.
"""

from __future__ import annotations

import os
import struct

import numpy as np

from ..errors import WavError

_PCM, _FLOAT, _EXTENSIBLE = 1, 3, 0xFFFE


# Encodings read: (format tag, bits per sample).
_SUPPORTED = {(_PCM, 8), (_PCM, 16), (_PCM, 24), (_PCM, 32), (_FLOAT, 32), (_FLOAT, 64)}


def _fail(path, field: str, rule: str, got) -> WavError:
    return WavError(f"{field} must be {rule}, got {got!r} (in {os.fspath(path)!r})")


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
    WavError
        (a ValueError) The file is missing, not RIFF/WAVE, truncated, or its fmt chunk is
        malformed or in an unsupported encoding; the message names the header field
        (``fmt.bits_per_sample``, ``fmt.channels``, ``fmt.block_align``, ...) and the file.
    """
    try:
        with open(path, "rb") as f:
            blob = f.read()
    except IsADirectoryError:
        raise WavError(f"path must be a WAV file, got the directory {os.fspath(path)!r}") from None
    except OSError as e:
        raise WavError(f"path must be a readable WAV file, got {os.fspath(path)!r}: {e.strerror}") from None
    if len(blob) < 12 or blob[:4] != b"RIFF" or blob[8:12] != b"WAVE":
        raise _fail(path, "header", "'RIFF' .... 'WAVE' (a RIFF/WAVE file)", bytes(blob[:12]))
    fmt = None
    data = None
    pos = 12
    while pos + 8 <= len(blob):
        chunk_id, size = blob[pos:pos + 4], struct.unpack("<I", blob[pos + 4:pos + 8])[0]
        body = blob[pos + 8:pos + 8 + size]
        if chunk_id == b"fmt " and fmt is None:
            if len(body) < 16:
                raise _fail(path, "fmt chunk size", ">= 16 bytes", len(body))
            tag, channels, rate, _, block_align, bits = struct.unpack("<HHIIHH", body[:16])
            if tag == _EXTENSIBLE:
                if len(body) < 26:
                    raise _fail(path, "fmt chunk size", ">= 26 bytes for WAVE_FORMAT_EXTENSIBLE", len(body))
                tag = struct.unpack("<H", body[24:26])[0]  # first two bytes of SubFormat GUID
            fmt = (tag, channels, rate, block_align, bits)
        elif chunk_id == b"data" and data is None:
            data = body  # a truncated data chunk keeps the whole frames it has
        pos += 8 + size + (size & 1)  # chunks are padded to even sizes
    if fmt is None:
        raise _fail(path, "fmt chunk", "present", "none")
    if data is None:
        raise _fail(path, "data chunk", "present", "none")
    tag, channels, rate, block_align, bits = fmt
    if tag not in (_PCM, _FLOAT):
        raise _fail(path, "fmt.format_tag", "1 (PCM) or 3 (IEEE float)", tag)
    if (tag, bits) not in _SUPPORTED:
        rule = "8, 16, 24 or 32 for PCM" if tag == _PCM else "32 or 64 for IEEE float"
        raise _fail(path, "fmt.bits_per_sample", rule, bits)
    if channels < 1:
        raise _fail(path, "fmt.channels", ">= 1", channels)
    if rate < 1:
        raise _fail(path, "fmt.sample_rate", ">= 1 Hz", rate)
    if block_align != channels * (bits // 8):
        raise _fail(path, "fmt.block_align", f"channels x bytes per sample = {channels * (bits // 8)}",
                    block_align)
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
    else:
        x = np.frombuffer(raw, "<f4" if bits == 32 else "<f8").astype(np.float64)
        if not np.all(np.isfinite(x)):
            # NaN or inf samples would pass silently into the DSP's finiteness check far
            # from the file; say where they come from.
            raise _fail(path, "data", "finite float samples (no NaN or inf)", "a non-finite sample")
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
