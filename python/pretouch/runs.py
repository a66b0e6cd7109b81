"""Output files that are whole or absent, and run manifests that say what a folder holds.

Two pieces any command that writes results can use:

- :func:`atomic_path`, :func:`atomic_write_text`, :func:`atomic_write_json`: each file is
  written to a temporary file in the same folder and then renamed over the target with
  :func:`os.replace` (atomic on POSIX within one file system), so an interrupted command
  leaves the old file or the new one, never half of one.
- :class:`RunManifest`: ``manifest.json`` in the output folder records the command, its
  seed and parameters, the package version, the start and end times, and each finished
  piece with its output files. It is rewritten after every piece and a last time, with
  the end time, when the run is complete. A rerun with the same seed and parameters
  resumes (finished pieces are skipped); one with other values is refused, so a folder
  never mixes two runs. While a piece runs (:meth:`RunManifest.piece`), files written
  through these helpers are recorded as its outputs, and JSON results carry the run's
  stamp (:meth:`RunManifest.stamp`) so a reader can check they belong to the run.

Example
-------
>>> import tempfile
>>> folder = tempfile.mkdtemp()
>>> m = RunManifest.open(folder, "example", seed=1, parameters={"n": 2})
>>> with m.piece("one"):
...     atomic_write_json(f"{folder}/one.json", {"value": 3})
>>> m.complete("one"), m.finish() is None
(True, True)
"""

from __future__ import annotations

import contextlib
import contextvars
import datetime
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from .errors import InputError

MANIFEST = "manifest.json"
_FORMAT = "pretouch-run-1"


@dataclass
class _Piece:
    name: str
    stamp: dict
    outputs: list[str] = field(default_factory=list)


_current: contextvars.ContextVar[_Piece | None] = contextvars.ContextVar("pretouch_run_piece", default=None)


def current_stamp() -> dict | None:
    """The stamp of the run piece being written now (None outside a piece)."""
    piece = _current.get()
    return piece.stamp if piece else None


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yields a temporary path beside ``path`` (same suffix, so writers that choose a
    format by extension still work); on success it replaces ``path``, on any exception
    it is removed and ``path`` is left as it was.

    The folder must exist. Inside a :meth:`RunManifest.piece`, ``path`` is recorded as
    one of the piece's outputs.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600 files; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    piece = _current.get()
    if piece is not None and path.name not in piece.outputs:
        piece.outputs.append(path.name)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Writes ``data`` to ``path`` atomically (flushed to disk before the rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Writes ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike, data: Any, default=None) -> None:
    """Writes ``data`` as indented JSON atomically; NaN and inf are refused (they are not
    JSON) with a ValueError naming the file."""
    try:
        text = json.dumps(data, indent=2, default=default, allow_nan=False)
    except ValueError as e:
        raise ValueError(f"{os.fspath(path)}: {e} (a result is NaN or infinite)") from None
    atomic_write_text(path, text + "\n")


def read_json(path: str | os.PathLike) -> Any:
    """Parses a JSON file, or raises InputError naming it (missing, unreadable,
    truncated or not JSON)."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot be read: {e}") from None
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: not valid JSON (truncated or damaged?) at line {e.lineno}: {e.msg}") from None


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _version() -> str:
    from . import __version__

    return __version__


class RunManifest:
    """What an output folder holds: one run's identity and its finished pieces.

    Use :meth:`open` to start or resume a run, :meth:`piece` around each piece of work,
    :meth:`finish` at the end, and :meth:`load` to read one back.
    """

    def __init__(self, folder, command: str, seed: int, parameters: dict, version: str, started: str,
                 finished: str | None = None, pieces: dict | None = None) -> None:
        self.folder = Path(folder)
        self.command = command
        self.seed = seed
        self.parameters = dict(parameters)
        self.version = version
        self.started = started
        self.finished = finished
        self.pieces: dict[str, dict] = dict(pieces or {})

    @property
    def path(self) -> Path:
        return self.folder / MANIFEST

    def stamp(self) -> dict:
        """What every result of this run carries: command, seed and parameters."""
        return {"command": self.command, "seed": self.seed, "parameters": self.parameters}

    @classmethod
    def load(cls, folder) -> "RunManifest":
        """Reads ``folder/manifest.json``; InputError naming it when missing or damaged."""
        path = Path(folder) / MANIFEST
        d = read_json(path)
        keys = ("format", "command", "seed", "parameters", "version", "started", "finished", "pieces")
        if not isinstance(d, dict) or d.get("format") != _FORMAT or any(k not in d for k in keys):
            raise InputError(f"{path}: not a pretouch run manifest (format {_FORMAT!r} with {list(keys)})")
        return cls(folder, d["command"], d["seed"], d["parameters"], d["version"], d["started"], d["finished"],
                   d["pieces"])

    @classmethod
    def open(cls, folder, command: str, seed: int, parameters: dict, fresh: bool = False) -> "RunManifest":
        """Starts a run in ``folder`` (created), or resumes the one there.

        Resuming needs the same command, seed and parameters (compared after a JSON round
        trip); otherwise InputError naming the manifest, so that two runs never share a
        folder. ``fresh`` forgets the folder's manifest and starts over (old files stay
        but belong to no run until rewritten).
        """
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        parameters = json.loads(json.dumps(parameters))
        if (folder / MANIFEST).exists() and not fresh:
            m = cls.load(folder)
            if (m.command, m.seed, m.parameters) != (command, seed, parameters):
                raise InputError(
                    f"{m.path}: the folder holds a run of {m.command!r} with seed {m.seed} and parameters "
                    f"{m.parameters}; this one has seed {seed} and parameters {parameters}. Use another output "
                    "folder, or start over there (reproduce --fresh)")
            m.finished = None  # running again
            m.save()
            return m
        m = cls(folder, command, seed, parameters, _version(), _now())
        m.save()
        return m

    def save(self) -> None:
        """Writes the manifest (atomically)."""
        atomic_write_json(self.path, {
            "format": _FORMAT, "command": self.command, "seed": self.seed, "parameters": self.parameters,
            "version": self.version, "started": self.started, "finished": self.finished, "pieces": self.pieces})

    def complete(self, name: str) -> bool:
        """Whether piece ``name`` finished and every output it recorded is still there."""
        entry = self.pieces.get(name)
        return bool(entry) and all((self.folder / f).is_file() for f in entry["outputs"])

    @contextlib.contextmanager
    def piece(self, name: str) -> Iterator[_Piece]:
        """Runs one piece: files written inside are its outputs; on success the piece is
        recorded (with its outputs and duration) and the manifest rewritten. On an
        exception nothing is recorded and the piece will run again on resume."""
        self.pieces.pop(name, None)
        self.save()  # while it runs, the piece is not complete
        piece = _Piece(name, self.stamp())
        token = _current.set(piece)
        start = datetime.datetime.now(datetime.timezone.utc)
        try:
            yield piece
        finally:
            _current.reset(token)
        seconds = (datetime.datetime.now(datetime.timezone.utc) - start).total_seconds()
        self.pieces[name] = {"outputs": sorted(piece.outputs), "seconds": round(seconds, 3), "finished": _now()}
        self.save()

    def finish(self) -> None:
        """Marks the run complete: the end time, written last."""
        self.finished = _now()
        self.save()

    def check_result(self, name: str, data: Any) -> None:
        """Refuses a result that is not this run's (InputError naming the file)."""
        stamp = data.get("run") if isinstance(data, dict) else None
        if stamp != self.stamp():
            got = "no run stamp" if stamp is None else f"seed {stamp.get('seed')}, parameters {stamp.get('parameters')}"
            raise InputError(f"{self.folder / name}: from another run ({got}; the manifest says seed {self.seed}, "
                             f"parameters {self.parameters}): the folder mixes runs; rerun with --fresh")
