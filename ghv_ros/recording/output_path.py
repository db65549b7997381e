"""Where a recording goes: its output path checked before a run starts, and the file written
under a temporary name and renamed onto that path only when it is finished.

The recorder writes ``<folder>/.<name>.partial`` (``partial_path``) and renames it onto
``<folder>/<name>`` in ``RunWriter.finish``, so the final path holds nothing, the file that was
there before, or a finished new file, never a half-written one. While its writer runs the
temporary file carries an exclusive ``flock``; a temporary file nobody holds is what a killed
recorder left behind (``ghv recover <name>`` finishes it).

ROS-free: ``ghv launch`` checks its ``--record`` path here before any node starts, and the
recorder node checks its ``output`` parameter the same way.
"""

from __future__ import annotations

import errno
import fcntl
import itertools
import os
import tempfile
import time
from pathlib import Path
from typing import BinaryIO

#: Suffix of the temporary file a recording is written to (after a leading dot).
PARTIAL_SUFFIX = ".partial"


def partial_path(path: str | os.PathLike) -> Path:
    """The temporary file of the recording ``path``: ``.<name>.partial`` in the same folder."""
    p = Path(path)
    return p.with_name(f".{p.name}{PARTIAL_SUFFIX}")


def is_locked(path: str | os.PathLike) -> bool:
    """True when a running writer holds the file ``path`` (an exclusive flock on it)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        os.close(fd)
    return False


def umasked(mode: int) -> int:
    """``mode`` as the process umask leaves it: what ``open`` gives a new file (``mkstemp`` and
    ``mkdtemp`` give 0600 and 0700 instead)."""
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


def _exists(p: Path) -> bool:
    """Whether anything (a dangling symbolic link included) is at ``p``; False where a path
    component is not a folder."""
    try:
        os.lstat(p)
    except (FileNotFoundError, NotADirectoryError):
        return False
    return True


def check_writable_path(path: str | os.PathLike, overwrite: bool,
                        option: str = "--overwrite") -> Path:
    """Refuse, with one line naming ``path`` and the reason, an output file that cannot be
    written there: a folder, something other than a regular file, an existing file (unless
    ``overwrite``; ``option`` is what the message names for that), a parent that is a file, a
    folder that cannot be created or written. Creates the missing folders; returns the path."""
    p = Path(path)
    if not str(path):
        raise ValueError("the output path is empty")
    try:
        if p.is_dir():
            raise ValueError(f"{p} is a folder; give a file path, e.g. {p / 'run.mcap'}")
        if _exists(p):
            if p.exists() and not p.is_file():
                raise ValueError(f"{p} exists and is not a regular file")
            if not overwrite:
                raise ValueError(f"{p} exists; {option} replaces it")
        ancestor = p.parent
        while not _exists(ancestor):
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise ValueError(f"{p}: {ancestor} is a file, not a folder")
    except PermissionError as exc:
        raise ValueError(f"{p}: cannot look at {exc.filename or p}: {exc.strerror}") from None
    folder = p.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{p}: cannot create the folder {folder}: {exc.strerror}") from None
    try:  # the one sure test of "writable": create a file there (unnamed: nothing is left)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise ValueError(f"{p}: cannot write in the folder {folder}: {exc.strerror}") from None
    return p


def check_output_path(path: str | os.PathLike, overwrite: bool,
                      option: str = "--overwrite") -> Path:
    """``check_writable_path`` for a recording, and its temporary file: refused while a running
    recorder holds it, and, unless ``overwrite``, when a killed recorder left it. Returns the
    path."""
    p = check_writable_path(path, overwrite, option)
    temp = partial_path(p)
    if _exists(temp):
        if is_locked(temp):
            raise ValueError(f"{p} is being recorded now by another recorder (it holds {temp})")
        if not overwrite:
            raise ValueError(f"{temp} is what a killed recorder left of {p}: `ghv recover {p}` "
                             f"finishes it, {option} discards it")
    return p


def default_output_path(folder: str | os.PathLike = "runs", now: float | None = None) -> Path:
    """``<folder>/run_<YYYYmmdd_HHMMSS>.mcap``, with ``_2``, ``_3``... appended while that name
    (or its temporary file) is taken, so that two runs started in one second do not collide."""
    stamp = time.strftime("%Y%m%d_%H%M%S", time.localtime(now))
    for n in itertools.count(1):
        p = Path(folder) / (f"run_{stamp}.mcap" if n == 1 else f"run_{stamp}_{n}.mcap")
        if not _exists(p) and not _exists(partial_path(p)):
            return p
    raise AssertionError("unreachable")  # pragma: no cover


def open_partial(path: str | os.PathLike, overwrite: bool) -> BinaryIO:
    """Create the temporary file of the recording ``path``, locked (exclusive flock) for as long
    as it is open. One that exists already is what a killed recorder left: taken over (emptied)
    with ``overwrite``, refused otherwise; one another writer holds is always refused."""
    temp = partial_path(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_CLOEXEC
    try:
        fd = os.open(temp, flags | os.O_EXCL, 0o666)
    except FileExistsError:
        if not overwrite:
            raise FileExistsError(errno.EEXIST, f"{temp} is what a killed recorder left of "
                                  f"{path}; `ghv recover {path}` finishes it") from None
        fd = os.open(temp, flags, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise FileExistsError(errno.EBUSY, f"{path} is being recorded now by another recorder "
                              f"(it holds {temp})") from None
    os.ftruncate(fd, 0)
    return os.fdopen(fd, "wb")


def publish(file: BinaryIO, temp: str | os.PathLike, path: str | os.PathLike,
            overwrite: bool) -> None:
    """Make the finished file ``temp`` (open as ``file``) the file ``path``: flushed to disk,
    renamed onto ``path`` (``os.replace``) with ``overwrite``; without it linked there, which
    fails rather than replace a file that appeared at ``path`` since the run was checked (then
    ``temp`` stays). ``file`` is closed in any case."""
    try:
        file.flush()
        os.fsync(file.fileno())
        if overwrite:
            os.replace(temp, path)
        else:
            try:
                os.link(temp, path)
            except FileExistsError:
                raise FileExistsError(errno.EEXIST, f"{path} appeared while it was being written; "
                                      f"the new file is {temp}") from None
            except OSError as exc:
                if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EXDEV):
                    raise
                if _exists(Path(path)):  # no hard links on this file system
                    raise FileExistsError(errno.EEXIST, f"{path} appeared while it was being "
                                          f"written; the new file is {temp}") from None
                os.replace(temp, path)
            else:
                os.unlink(temp)
        _fsync_folder(Path(path).parent)
    finally:
        file.close()


def _fsync_folder(folder: Path) -> None:
    """The rename survives a crash once its folder is on disk too."""
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
