"""File formats: WAV audio (point clouds are in :mod:`pretouch.perception`)."""

from .wav import read_wav, write_wav

__all__ = ["read_wav", "write_wav"]
