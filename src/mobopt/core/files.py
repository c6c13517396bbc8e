"""Output files: check a destination before the work starts, then write it safely.

* :func:`check_output` refuses (with :class:`~mobopt.core.errors.InstanceError`, exit status 2)
  a destination that cannot be written: a folder, a path ending in a slash, a path under a file, a
  folder without write permission, a socket... Missing parent folders are fine (they are created when writing).
* :func:`write_text` / :func:`write_bytes` / :func:`output_path` write a regular (or absent)
  destination through a temporary file in the same folder and :func:`os.replace` it in place, so
  a failure leaves the old file untouched and no temporary behind. A **symlink** is written
  through to its target (atomically, the link stays a link); a **FIFO, character or block
  device** is opened and written directly (it is never renamed over); a FIFO that no process
  reads is refused at once (:class:`NoReaderError`) instead of blocking.
* :class:`OutputGroup` does the same for several outputs of one command, all or nothing: every
  temporary is written first, then all are renamed.

Only the standard library and :mod:`mobopt.core.errors` are imported here.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

from mobopt.core.errors import InstanceError

__all__ = [
    "check_output",
    "check_output_dir",
    "write_text",
    "write_bytes",
    "output_path",
    "write_with",
    "OutputGroup",
    "scratch_folder",
    "keep_scratch",
]


def _err(path: str | os.PathLike[str], what: str | None, message: str) -> InstanceError:
    return InstanceError(message, what, str(path))


def _is_special(mode: int) -> bool:
    return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode) or stat.S_ISBLK(mode)


def _target(path: Path) -> Path:
    """The file a write to ``path`` lands in: ``path`` itself, or the end of its symlink chain."""
    if path.is_symlink():
        return Path(os.path.realpath(path))
    return path


def _first_existing(folder: Path) -> Path:
    p = folder
    while not os.path.lexists(p):
        if p.parent == p:
            break
        p = p.parent
    return p


def check_output(path: str | os.PathLike, what: str | None = "output") -> Path:
    """Refuse a destination that cannot be written, before any work starts.

    Returns the path as a :class:`~pathlib.Path`. Missing parent folders are accepted when the
    nearest existing ancestor is a writable folder (they are created on writing). ``what`` names
    the option or field in the error (``--json``, ``-o``).
    """
    if path is None or str(path) == "":
        raise _err(path, what, "empty output path")
    if str(path).endswith(
        ("/", os.sep)
    ):  # Path() would drop the slash and write a file of that name
        raise _err(path, what, "ends with a slash (a folder); give a file name")
    p = Path(path)
    t = _target(p)
    try:
        st = os.stat(t) if os.path.lexists(t) else None
    except OSError as exc:  # a symlink loop, a path through a non-folder, ...
        raise _err(p, what, f"cannot write here ({exc.strerror or exc})") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise _err(p, what, "is a directory; give a file name")
        if _is_special(st.st_mode):
            if not os.access(t, os.W_OK):
                raise _err(p, what, "not writable (permission denied)")
            return p
        if not stat.S_ISREG(st.st_mode):
            raise _err(p, what, "is not a regular file, FIFO or device; refusing to write to it")
        if not os.access(t, os.W_OK):
            raise _err(p, what, "the existing file is not writable (permission denied)")
    _check_writable_folder(t.parent if str(t.parent) else Path("."), p, what)
    return p


def _check_writable_folder(folder: Path, p: str | os.PathLike[str], what: str | None) -> None:
    """The nearest existing ancestor of ``folder`` must be a folder we may write into."""
    anc = _first_existing(folder)
    if not anc.is_dir():
        raise _err(p, what, f"its parent {str(anc)!r} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise _err(p, what, f"folder {str(anc)!r} is not writable (permission denied)")


def check_output_dir(path: str | os.PathLike, what: str | None = "output") -> Path:
    """Refuse an output *folder* that is a file, lies under a file, or cannot be written."""
    if path is None or str(path) == "":
        raise _err(path, what, "empty output folder")
    p = Path(path)
    if os.path.lexists(p) and not p.is_dir():
        raise _err(p, what, "is a file, not a folder; give a folder for the report")
    _check_writable_folder(p, p, what)
    return p


def _os_error(path: str | os.PathLike[str], what: str | None, exc: OSError) -> InstanceError:
    return _err(path, what, f"cannot write ({exc.strerror or exc.__class__.__name__})")


def _new_temp(folder: Path, name: str, suffix: str) -> Path:
    """Create (exclusively) an empty temporary file in ``folder``; mode as for a new file."""
    for _ in range(100):
        tmp = folder / f".{name}.{os.getpid()}-{os.urandom(4).hex()}.tmp{suffix}"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"no free temporary name in {folder}")  # pragma: no cover


def _unlink(p: Path | None) -> None:
    if p is not None:
        with contextlib.suppress(OSError):
            os.unlink(p)


class NoReaderError(OSError):
    """A FIFO that no process has open for reading (writing to it would block for ever)."""


def _open_special(target: Path) -> BinaryIO:
    """Open a FIFO or a device for writing without blocking on a FIFO nobody reads: the open is
    non-blocking (it fails at once without a reader), the writes after it block as usual."""
    try:
        mode = os.stat(target).st_mode
    except OSError:
        mode = 0
    if not stat.S_ISFIFO(mode):
        return open(target, "wb")
    try:
        fd = os.open(target, os.O_WRONLY | os.O_NONBLOCK)
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise NoReaderError(exc.errno, "no process is reading this FIFO") from None
        raise
    os.set_blocking(fd, True)
    return os.fdopen(fd, "wb")


class _Pending:
    """One output being written: its temporary, and how to put it in place."""

    def __init__(self, path: Path, what: str | None, suffix: str | None = None):
        self.path = path
        self.what = what
        self.target = _target(path)
        self.tmp: Path | None
        try:
            st = os.stat(self.target)
        except OSError:
            st = None
        self.special = st is not None and _is_special(st.st_mode)
        self.mode = (
            stat.S_IMODE(st.st_mode) if st is not None and stat.S_ISREG(st.st_mode) else None
        )
        if suffix is None:  # writers pick their format from the extension
            suffix = "".join(self.target.suffixes[-1:])
        if self.special:
            self.tmp = _new_temp(Path(tempfile.gettempdir()), "mobopt-out", suffix)
        else:
            folder = self.target.parent
            folder.mkdir(parents=True, exist_ok=True)
            self.tmp = _new_temp(folder, self.target.name, suffix)

    def commit(self) -> None:
        assert self.tmp is not None, "committed twice"
        if self.special:  # write through; never rename over a FIFO or a device
            with open(self.tmp, "rb") as src, _open_special(self.target) as dst:
                shutil.copyfileobj(src, dst)
            _unlink(self.tmp)
        else:
            if self.mode is not None:
                with contextlib.suppress(OSError):
                    os.chmod(self.tmp, self.mode)
            os.replace(self.tmp, self.target)
        self.tmp = None

    def discard(self) -> None:
        _unlink(self.tmp)
        self.tmp = None


class OutputGroup:
    """Several outputs of one command, all or nothing.

    ::

        with OutputGroup() as out:
            out.write_text("a.json", text)
            with out.path("b.png") as tmp:
                fig.savefig(tmp)
        # both are in place here; on any exception neither was touched and no temporary remains
    """

    def __init__(self) -> None:
        self._pending: list[_Pending] = []

    def __enter__(self) -> OutputGroup:
        return self

    def _add(
        self, path: str | os.PathLike[str], what: str | None, suffix: str | None = None
    ) -> _Pending:
        check_output(path, what)
        try:
            pend = _Pending(Path(path), what, suffix)
        except OSError as exc:
            raise _os_error(path, what, exc) from None
        self._pending.append(pend)
        return pend

    @contextlib.contextmanager
    def path(
        self, path: str | os.PathLike, what: str | None = "output", suffix: str | None = None
    ) -> Iterator[str]:
        """A temporary path for a writer that needs a file name; it ends in ``suffix`` (default:
        the destination's extension)."""
        pend = self._add(path, what, suffix)
        try:
            yield str(pend.tmp)
        except OSError as exc:
            raise _os_error(path, what, exc) from None

    def write_bytes(
        self, path: str | os.PathLike, data: bytes, what: str | None = "output"
    ) -> None:
        pend = self._add(path, what)
        assert pend.tmp is not None  # a new output holds its temporary until committed
        try:
            with open(pend.tmp, "wb") as fh:
                fh.write(data)
                fh.flush()
        except OSError as exc:
            raise _os_error(path, what, exc) from None

    def write_text(self, path: str | os.PathLike, text: str, what: str | None = "output") -> None:
        self.write_bytes(path, text.encode("utf-8"), what)

    def commit(self) -> None:
        """Put every output in place; when one fails, undo the ones already renamed (their
        earlier files come back from hard-link backups) and remove every temporary."""
        pending, self._pending = self._pending, []
        pending.sort(key=lambda p: p.special)  # write-through (cannot be undone) last
        done: list[tuple[_Pending, Path | None, bool]] = []
        try:
            for pend in pending:
                backup, existed = None, os.path.lexists(pend.target)
                if len(pending) > 1 and existed and not pend.special:
                    with contextlib.suppress(OSError):
                        backup = _new_temp(pend.target.parent, pend.target.name, ".bak")
                        os.unlink(backup)
                        os.link(pend.target, backup)
                try:
                    pend.commit()
                except OSError as exc:
                    _unlink(backup)
                    raise _os_error(pend.path, pend.what, exc) from None
                done.append((pend, backup, existed))
        except BaseException:
            for pend, backup, existed in reversed(done):
                with contextlib.suppress(OSError):
                    if backup is not None:
                        os.replace(backup, pend.target)
                    elif not existed and not pend.special:
                        os.unlink(pend.target)
            raise
        finally:
            for pend in pending:
                pend.discard()
        for _, backup, _ in done:
            _unlink(backup)

    def discard(self) -> None:
        pending, self._pending = self._pending, []
        for pend in pending:
            pend.discard()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def write_bytes(path: str | os.PathLike, data: bytes, what: str | None = "output") -> None:
    """Write ``data`` to ``path`` safely (see the module docstring)."""
    with OutputGroup() as g:
        g.write_bytes(path, data, what)


def write_text(path: str | os.PathLike, text: str, what: str | None = "output") -> None:
    """Write ``text`` (UTF-8) to ``path`` safely (see the module docstring)."""
    write_bytes(path, text.encode("utf-8"), what)


@contextlib.contextmanager
def output_path(
    path: str | os.PathLike, what: str | None = "output", suffix: str | None = None
) -> Iterator[str]:
    """A temporary path to hand to a writer that needs a file name (``savefig``, Pyomo's
    ``model.write``); put in place on success, removed on failure. The temporary keeps the
    destination's extension so such writers pick the same format."""
    with OutputGroup() as g:
        with g.path(path, what, suffix) as tmp:
            yield tmp


def write_with(
    path: str | os.PathLike, writer: Callable[[str], object], what: str | None = "output"
) -> None:
    """``writer(tmp_path)`` then put the file in place (all or nothing)."""
    with output_path(path, what) as tmp:
        writer(tmp)


_SCRATCH: list[str] = []
_KEEP = False


def _remove_scratch() -> None:
    if not _KEEP:
        for path in _SCRATCH:
            shutil.rmtree(path, ignore_errors=True)


def scratch_folder(prefix: str = "mobopt-") -> Path:
    """A new temporary folder removed when the process exits, unless :func:`keep_scratch` was
    called (a result file written by the command refers to the files in it)."""
    import atexit

    if not _SCRATCH:
        atexit.register(_remove_scratch)
    path = tempfile.mkdtemp(prefix=prefix)
    _SCRATCH.append(path)
    return Path(path)


def keep_scratch() -> None:
    """Keep this process's scratch folders after exit (a written result names files in them)."""
    global _KEEP
    _KEEP = True
