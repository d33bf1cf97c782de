"""The run directory: ``config.json`` (the resolved config) and ``runs.jsonl`` (one run a line).

Crash safety: each record is one ``write`` of one complete line to the file, opened for appending
for that record (a file replaced meanwhile gets it), then ``fsync``-ed before the next run is
counted as done. A process killed at any point
(SIGKILL included) leaves at most one torn line at the end of ``runs.jsonl``; :meth:`RunStore.open`
cuts it off (that run simply runs again), so resuming loses nothing and duplicates nothing.
``config.json`` is written once, atomically (temporary file, ``fsync``, rename), before the first
run. A second runner on the same directory is refused (an exclusive ``flock`` on ``DIR/.lock``
where the platform has one).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

from habc_gym.errors import InputError
from habc_gym.experiments.config import fingerprint

__all__ = ["CONFIG_FILE", "RUNS_FILE", "RunStore", "read_runs", "require_unique", "run_key"]

CONFIG_FILE = "config.json"
RUNS_FILE = "runs.jsonl"
LOCK_FILE = ".lock"


def run_key(record: dict[str, Any]) -> tuple[str, str, int]:
    """``(instance, algorithm, seed)`` of a record."""
    return record["instance"], record["algorithm"], int(record["seed"])


def read_runs(path: str | Path, repair: bool = False) -> list[dict[str, Any]]:
    """The records of a ``runs.jsonl``.

    A last line without its newline is a run killed mid-write: it is ignored, and with ``repair``
    cut off the file. A complete line that is not a JSON record is an error.

    Raises:
        InputError: a malformed complete line (the message names the file and line).
    """
    path = Path(path)
    if not path.exists():
        return []
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):
        if repair:
            with open(path, "r+b") as fh:
                fh.truncate(end)
                fh.flush()
                os.fsync(fh.fileno())
        data = data[:end]
    records = []
    for number, line in enumerate(data.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
            run_key(record)
        except (ValueError, KeyError, TypeError):
            raise InputError(f"{path}: line {number} is not a run record (expected one JSON object with "
                             "instance, algorithm, seed)") from None
        records.append(record)
    return records


class RunStore:
    """Append-only store of one experiment's runs (see the module docstring).

    Use :meth:`open`; then :attr:`done` holds the keys already stored and :meth:`append` adds one.
    """

    def __init__(self, folder: Path, records: list[dict[str, Any]], lock: Any) -> None:
        self.folder = folder
        self.records = records
        self.done = {run_key(r) for r in records}
        self._lock = lock

    @classmethod
    def open(cls, folder: str | Path, resolved: dict[str, Any]) -> RunStore:
        """Open (creating it if needed) the run directory of an experiment.

        Raises:
            InputError: the directory holds another experiment's config, another runner holds it, a
                record duplicates a run or does not belong to the config, or it cannot be created.
        """
        folder = Path(folder)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{folder}: cannot create the run directory ({exc.strerror or exc})") from None
        if not folder.is_dir():
            raise InputError(f"{folder}: expected a directory for the runs")
        lock = _lock(folder)
        try:
            return cls._open_locked(folder, resolved, lock)
        except BaseException:
            if lock is not None:
                lock.close()
            raise

    @classmethod
    def _open_locked(cls, folder: Path, resolved: dict[str, Any], lock: Any) -> RunStore:
        config_path = folder / CONFIG_FILE
        if config_path.exists():
            try:
                stored = json.loads(config_path.read_text(encoding="utf-8"))["config"]
            except (OSError, ValueError, KeyError, TypeError):
                raise InputError(f"{config_path}: cannot be read as a run directory's config.json") from None
            _same_experiment(folder, stored, resolved)
        elif (folder / RUNS_FILE).exists() and (folder / RUNS_FILE).stat().st_size > 0:
            raise InputError(f"{folder}: holds {RUNS_FILE} but no {CONFIG_FILE}; expected an empty or new --out DIR")
        else:
            _write_atomic(config_path, json.dumps({"config": resolved}, indent=1) + "\n")
        size = (folder / RUNS_FILE).stat().st_size if (folder / RUNS_FILE).exists() else 0
        records = read_runs(folder / RUNS_FILE, repair=True)
        if (folder / RUNS_FILE).exists() and (folder / RUNS_FILE).stat().st_size < size:
            print(f"{folder / RUNS_FILE}: dropped an incomplete last line (a run killed while writing); "
                  "it runs again", file=sys.stderr)
        wanted = {(i["name"], a, int(s)) for i in resolved["instances"] for a in resolved["algorithms"]
                  for s in resolved["seeds"]}
        for key in require_unique(folder / RUNS_FILE, records):
            if key not in wanted:
                raise InputError(f"{folder / RUNS_FILE}: run {key} is not part of the config")
        return cls(folder, records, lock)

    def append(self, record: dict[str, Any]) -> None:
        """Store one run: one line, flushed and fsync-ed before returning."""
        key = run_key(record)
        if key in self.done:
            raise ValueError(f"run {key} is already stored")
        line = (json.dumps(record, allow_nan=False, separators=(",", ":")) + "\n").encode()
        # opened for each run: a file replaced under a long experiment (a checkout, a copy put back)
        # gets the next runs, where a descriptor kept open would write them to the old, unlinked file
        fd = os.open(self.folder / RUNS_FILE, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            view = memoryview(line)
            while view:
                written = os.write(fd, view)
                view = view[written:]
            os.fsync(fd)
        finally:
            os.close(fd)
        self.done.add(key)
        self.records.append(record)

    def close(self) -> None:
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def require_unique(path: Path, records: list[dict[str, Any]]) -> list[tuple[str, str, int]]:
    """The run keys of ``records`` (read from ``path``), in order; an InputError naming the file
    and the run when one is stored twice (a copied line would count twice in every table)."""
    keys: list[tuple[str, str, int]] = []
    seen: set[tuple[str, str, int]] = set()
    for record in records:
        key = run_key(record)
        if key in seen:
            raise InputError(f"{path}: run {key} is stored twice; expected each run once")
        seen.add(key)
        keys.append(key)
    return keys


def _same_experiment(folder: Path, stored: dict[str, Any], resolved: dict[str, Any]) -> None:
    old, new = fingerprint(stored), fingerprint(resolved)
    if old == new:
        return
    differ = [k for k in new if old.get(k) != new.get(k)]
    raise InputError(f"{folder}: holds runs of another config ({', '.join(differ)} differ from "
                     f"{folder / CONFIG_FILE}); rerun with the original config or use a new --out DIR")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _lock(folder: Path) -> Any:
    """An exclusive lock on the directory, held until the store closes (None without ``fcntl``)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        return None
    fh = open(folder / LOCK_FILE, "a")
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise InputError(f"{folder}: another habc-gym experiment is writing to this directory") from None
    return fh
