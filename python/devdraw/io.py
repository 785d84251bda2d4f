"""Files: the one place devdraw writes and reads them.

Every writer of the package goes through :func:`atomic_write`: the content goes to a temporary
file beside the target, is flushed and fsynced, then renamed over the target, so a crash (or
``kill -9``) leaves either the old file or the new one, never half of one, and no temporary file
behind. On top of it:

- :func:`write_text`, :func:`write_json` / :func:`read_json` (numpy scalars and arrays become
  plain JSON; NaN and infinity become ``null``), :func:`write_csv` (rows of dicts);
- :func:`save_npz` (plain arrays) and :func:`save_versioned_npz` / :func:`load_versioned_npz`:
  an ``.npz`` whose ``meta`` entry (JSON) names its format and version, read back with one
  :class:`~devdraw.FormatError` for anything that is not such a file (corrupt, truncated, foreign,
  another version). Both take a path or an open binary file object.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import re
import shutil
import tempfile
import zipfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any, BinaryIO, Union

import numpy as np

from devdraw.errors import FormatError

__all__ = [
    "PathLike",
    "atomic_write",
    "temporary_dir",
    "replace_dir",
    "remove_stale_temporaries",
    "link_or_copy",
    "write_text",
    "write_bytes",
    "jsonable",
    "write_json",
    "read_json",
    "write_csv",
    "save_npz",
    "save_versioned_npz",
    "load_versioned_npz",
]

PathLike = Union[str, "os.PathLike[str]"]
"""A file system path."""


@contextlib.contextmanager
def _temporary_file(path: Path) -> Iterator[tuple[int, str]]:
    """A new temporary file beside ``path`` (creating missing parent folders), named so that
    :func:`remove_stale_temporaries` knows whose it is: yields (its open descriptor, its name);
    removed if the body raises (or is interrupted). The body renames it into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.devdraw-{os.getpid()}-", suffix=".tmp", dir=path.parent)
    try:
        yield fd, tmp
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write(path: PathLike, write: Callable[[IO[Any]], object], *, binary: bool = False) -> Path:
    """Calls ``write(f)`` on a temporary file beside ``path`` (text, UTF-8, or binary), fsyncs it and
    renames it over ``path``; on any error (or interrupt) the temporary file is removed and
    ``path`` is left as it was. Creates missing parent folders. Returns ``path``."""
    path = Path(path)
    with _temporary_file(path) as (fd, tmp):
        f: IO[Any] = os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8", newline="")
        with f:
            with contextlib.suppress(OSError):  # a file system without modes (vfat) keeps its own
                os.fchmod(f.fileno(), _mode(path))
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    return path


def _umask() -> int:
    """The process's umask now: from /proc (Linux), else by setting it and putting it back."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _mode(path: Path, *, folder: bool = False) -> int:
    """The mode a rewrite of ``path`` keeps (its own, when it exists), else the one the umask gives."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        return (0o777 if folder else 0o666) & ~_umask()


# The temporary names of a writer: ``.NAME.devdraw-PID-RANDOM.tmp`` (atomic_write's files),
# ``.NAME.devdraw-tmp-PID-RANDOM`` (temporary_dir's folders) and ``.NAME.devdraw-old-PID-RANDOM``
# (replace_dir's old folder, moved aside).
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.devdraw-(?:(?P<kind>tmp|old)-)?(?P<pid>\d{1,10})-\w+?(?P<file>\.tmp)?$")


def temporary_dir(target: PathLike) -> Path:
    """A new, empty folder beside ``target`` to build it in before renaming it into place
    (named so that :func:`remove_stale_temporaries` knows whose it is)."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.devdraw-tmp-{os.getpid()}-", dir=target.parent))
    tmp.chmod(_mode(target, folder=True))  # mkdtemp's 0700 → the mode mkdir would give
    return tmp


def replace_dir(tmp: PathLike, target: PathLike) -> Path:
    """Renames the finished folder ``tmp`` to ``target``, replacing an old folder there: the old
    one is moved aside first and removed after. An error between the two renames moves it back;
    a kill there leaves it aside, and :func:`remove_stale_temporaries` puts it back in place."""
    tmp, target = Path(tmp), Path(target)
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.devdraw-old-{os.getpid()}-", dir=target.parent))
        os.replace(target, old / target.name)
        try:
            os.replace(tmp, target)
        except BaseException:
            os.replace(old / target.name, target)
            old.rmdir()
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, target)
    return target


def _link_or_copy_file(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:  # another file system, or one without hard links
        shutil.copy2(src, dst)


def link_or_copy(src: PathLike, dst: PathLike) -> Path:
    """Puts the file or folder ``src`` at ``dst`` (replacing what is there) as hard links where the
    file system allows, copies elsewhere, atomically: built beside ``dst`` under a temporary name
    (:func:`temporary_dir`, or an :func:`atomic_write` name for a file), then renamed into place.
    For outputs that are never written in place again (devdraw's are replaced by renames), so the
    two names can share the data. Returns ``dst``."""
    src, dst = Path(src), Path(dst)
    if not src.exists():
        raise FileNotFoundError(f"{src} does not exist")
    if src.is_dir():
        tmp = temporary_dir(dst)
        try:
            shutil.copytree(src, tmp / "x", copy_function=_link_or_copy_file)
            replace_dir(tmp / "x", dst)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return dst
    with _temporary_file(dst) as (fd, name):
        os.close(fd)
        os.unlink(name)  # the name only: the link (or copy) takes it
        _link_or_copy_file(str(src), name)
        os.replace(name, dst)
    return dst


def _alive(pid: int) -> bool:
    """Whether process ``pid`` of this PID namespace lives (a writer in another container would
    look dead: run one job per folder there)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # another user's live process, or not a PID: keep the file
    return True


def remove_stale_temporaries(folder: PathLike) -> list[Path]:
    """Removes the temporary files and folders that killed writers left in ``folder`` (those of
    :func:`atomic_write` and :func:`temporary_dir` whose process is gone; a live writer's are
    kept). Run at the start of every resumable job. Returns what was removed."""
    folder = Path(folder)
    removed: list[Path] = []
    if not folder.is_dir():
        return removed
    for p in sorted(folder.iterdir()):
        m = _TEMPORARY.match(p.name)
        if m is None or (m.group("kind") is None) != (m.group("file") is not None) or _alive(int(m.group("pid"))):
            continue
        if m.group("kind") == "old" and not (folder / m.group("name")).exists() and (p / m.group("name")).is_dir():
            os.replace(p / m.group("name"), folder / m.group("name"))  # killed between replace_dir's renames
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        removed.append(p)
    return removed


def write_text(path: PathLike, text: str) -> Path:
    """Writes ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda f: f.write(text))


def write_bytes(path: PathLike, data: bytes) -> Path:
    """Writes ``data`` to ``path`` atomically."""
    return atomic_write(path, lambda f: f.write(data), binary=True)


def jsonable(o: Any) -> Any:
    """``o`` with numpy arrays and scalars turned into lists and Python numbers, tuples into lists,
    keys into strings, and non-finite floats into ``None`` (JSON has no NaN)."""
    if isinstance(o, Mapping):
        return {str(k): jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return jsonable(o.tolist())
    if isinstance(o, (np.bool_, bool)):
        return bool(o)
    if isinstance(o, (np.floating, float)):
        v = float(o)
        return v if math.isfinite(v) else None
    if isinstance(o, np.integer):
        return int(o)
    return o


def write_json(path: PathLike, obj: Any, *, indent: int | None = 1) -> Path:
    """Writes ``jsonable(obj)`` as JSON to ``path`` atomically."""
    return atomic_write(path, lambda f: json.dump(jsonable(obj), f, indent=indent))


def read_json(path: PathLike) -> Any:
    """Reads a JSON file; raises :class:`~devdraw.FormatError` if it is not valid JSON."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise FormatError(f"{path} is not a readable JSON file: {e}") from e


def _csv_cell(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}" if math.isfinite(float(v)) else ""
    return v


def write_csv(path: PathLike, rows: Iterable[Mapping[str, Any]], *, columns: list[str] | None = None) -> Path:
    """Writes rows (dicts) as CSV with a header (``columns``, default every row's keys in the order
    they first appear; a row without a column leaves its cell empty); floats are written with 6
    significant digits and non-finite ones as empty cells. No rows and no ``columns`` give an
    empty file."""
    rows = list(rows)
    cols = columns if columns is not None else list(dict.fromkeys(k for row in rows for k in row))
    buf = io.StringIO()
    if cols:
        w = csv.DictWriter(buf, fieldnames=cols)
        w.writeheader()
        for row in rows:
            w.writerow({k: _csv_cell(v) for k, v in row.items()})
    return write_text(path, buf.getvalue())


def save_npz(path: PathLike, arrays: Mapping[str, np.ndarray], *, compressed: bool = False) -> Path:
    """Writes ``arrays`` as an ``.npz`` to ``path`` atomically."""
    save = np.savez_compressed if compressed else np.savez
    named: dict[str, Any] = dict(arrays)  # typed loosely: numpy's stubs read ** as its keyword options
    return atomic_write(path, lambda f: save(f, **named), binary=True)


def save_versioned_npz(
    target: PathLike | BinaryIO,
    arrays: Mapping[str, np.ndarray],
    *,
    format: str,
    version: int,
    meta: Mapping[str, Any] | None = None,
) -> None:
    """Writes ``arrays`` and a ``meta`` entry (JSON: ``format``, ``version`` and ``meta``'s items) as
    an ``.npz``: atomically to a path, or into an open binary file object."""
    if "meta" in arrays:
        raise ValueError("'meta' is reserved for the file's metadata")
    header = {"format": format, "version": int(version), **(meta or {})}
    payload: dict[str, Any] = {**arrays, "meta": np.array(json.dumps(jsonable(header)))}
    if isinstance(target, (str, os.PathLike)):
        atomic_write(target, lambda f: np.savez(f, **payload), binary=True)
    else:
        np.savez(target, **payload)


def load_versioned_npz(
    source: PathLike | BinaryIO, *, format: str, version: int
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Reads a file written by :func:`save_versioned_npz` (a path or an open binary file object):
    (arrays without ``meta``, metadata). Anything else — a missing, corrupt, truncated or foreign
    file, another format or version — raises :class:`~devdraw.FormatError`."""
    if isinstance(source, (str, os.PathLike)):
        # Opened here and closed whatever happens: np.load leaks the handle of a path whose zip
        # directory is damaged (a ResourceWarning, an error under pytest's filterwarnings).
        try:
            with open(source, "rb") as opened:
                return load_versioned_npz(opened, format=format, version=version)
        except FileNotFoundError as e:
            raise FormatError(f"{os.fspath(source)} does not exist") from e
        except IsADirectoryError as e:
            raise FormatError(f"{os.fspath(source)} is a directory, not a readable {format} file") from e
        except OSError as e:  # no permission, an I/O error
            raise FormatError(f"{os.fspath(source)} is not a readable {format} file: {e.strerror or e}") from e
    name = getattr(source, "name", "the file")
    try:
        with np.load(source, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError, TypeError) as e:
        raise FormatError(f"{name} is not a readable {format} file: {e}") from e
    try:
        meta = json.loads(str(data.pop("meta")))
    except (KeyError, json.JSONDecodeError) as e:
        raise FormatError(f"{name} is not a {format} file (no devdraw metadata)") from e
    if not isinstance(meta, dict) or meta.get("format") != format:
        got = meta.get("format") if isinstance(meta, dict) else None
        raise FormatError(f"{name} is not a {format} file (format {got!r})")
    if meta.get("version") != version:
        raise FormatError(
            f"{name} has {format} format version {meta.get('version')}; this devdraw reads version {version}"
        )
    return data, meta
