"""Output folders that are complete or visibly incomplete, never mixed.

A command writes its files into a temporary folder inside its output folder,
then, under the folder's lock, removes the manifest (the folder is now
visibly incomplete), removes the files of an earlier run that this one did
not write, moves the new files in and writes ``MANIFEST.sha256`` last: one
``HEX  NAME`` line per file (the format of ``sha256sum``, so
``sha256sum -c MANIFEST.sha256`` checks a folder by hand).  A reader checks
the manifest before it trusts a file, so a folder killed in any window, a
file of another run, or an edited file is refused with one line.

Nothing is opened through a symlink that leads out of the folder: the lock
is opened with O_NOFOLLOW, readers refuse such links, and every write is a
rename of a file made with O_EXCL in the folder itself.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import shutil
import tempfile
from pathlib import Path

from .errors import HexcpgError, os_cause
from .files import file_digest, write_text

MANIFEST = "MANIFEST.sha256"
LOCK_FILE = ".hexcpg.lock"
TMP_PREFIX = ".hexcpg-tmp-"


def inside(folder: Path, path: Path) -> bool:
    """Whether ``path`` (followed through any symlinks) lies in ``folder``."""
    root = os.path.realpath(folder)
    return os.path.commonpath([root, os.path.realpath(path)]) == root


def check_inside(folder: Path, path: Path) -> Path:
    """``path`` if it does not lead out of ``folder`` through a symlink, else a one-line error."""
    if os.path.islink(path) and not inside(folder, path):
        raise HexcpgError(f"{path} is a symlink that leads out of {folder} ({os.path.realpath(path)}); "
                          "hexcpg does not read or write through it")
    return Path(path)


def check_writable(out: Path, what: str = "--out") -> Path:
    """``out`` created if needed and proved writable (a file made and removed
    in it), before any work starts; else a one-line error naming the cause."""
    out = Path(out)
    if not str(out).strip():
        raise HexcpgError(f"{what} must name a folder, got ''")
    if os.path.islink(out) and not os.path.exists(out):
        raise HexcpgError(f"{what} {out} is a symlink to {os.readlink(out)!r}, which does not exist")
    if out.exists() and not out.is_dir():
        raise HexcpgError(f"{what} {out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=TMP_PREFIX + "probe-", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise HexcpgError(f"cannot write into {out}: {os_cause(e)}") from None
    return out


def check_file_target(path: Path, what: str = "--out") -> Path:
    """``path`` if a file can be written there (not a folder, its folder
    writable), checked before the work that produces it."""
    path = Path(path)
    if path.is_dir():
        raise HexcpgError(f"{what} {path} is a folder; a file is meant here")
    check_writable(path.parent if str(path.parent) else Path("."), f"the folder of {what}")
    return path


@contextlib.contextmanager
def locked(out: Path):
    """Hold ``out``'s write lock (one writer at a time), or a one-line error.
    The lock file is never followed if it is a symlink."""
    path = Path(out) / LOCK_FILE
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as e:
        if e.errno == errno.ELOOP:
            raise HexcpgError(f"{path} is a symlink; hexcpg does not write through it (remove it)") from None
        raise HexcpgError(f"cannot lock {out}: {os_cause(e)}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise HexcpgError(f"another hexcpg is writing into {out}; wait for it or choose another --out") from None
        yield
    finally:
        os.close(fd)


def _alive(pid: str) -> bool:
    try:
        os.kill(int(pid), 0)
    except (ValueError, ProcessLookupError):
        return False
    except PermissionError:
        return True
    return True


def staging_folder(out: Path) -> Path:
    """A new temporary folder inside ``out`` (those of killed runs removed first)."""
    out = Path(out)
    with locked(out):
        for stale in out.glob(TMP_PREFIX + "*"):  # left by a killed run (its process is gone)
            if stale.is_dir() and not stale.is_symlink() and not _alive(stale.name[len(TMP_PREFIX):].split("-")[0]):
                shutil.rmtree(stale, ignore_errors=True)
    return Path(tempfile.mkdtemp(prefix=f"{TMP_PREFIX}{os.getpid()}-", dir=out))


@contextlib.contextmanager
def staged(out: Path):
    """A staging folder inside ``out`` for one run's files, removed
    afterwards; an error about a staged file names the file's place in
    ``out`` (the staging folder is an implementation detail)."""
    tmp = staging_folder(out)
    try:
        yield tmp
    except HexcpgError as e:
        raise HexcpgError(str(e).replace(str(tmp), str(out))) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def read_manifest(folder: Path) -> dict[str, str] | None:
    """name -> SHA-256 of a folder's manifest, or None when it has none."""
    path = check_inside(folder, Path(folder) / MANIFEST)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError) as e:
        raise HexcpgError(f"{path} cannot be read: {getattr(e, 'strerror', None) or e}") from None
    out = {}
    for line in text.splitlines():
        digest, sep, name = line.partition("  ")
        if not sep or len(digest) != 64 or "/" in name:
            raise HexcpgError(f"{path} is damaged (line {line[:40]!r})")
        out[name] = digest
    return out


def write_manifest(folder: Path, digests: dict[str, str]) -> None:
    write_text(Path(folder) / MANIFEST, "".join(f"{d}  {n}\n" for n, d in sorted(digests.items())))


def verify(folder: Path, names: tuple[str, ...] | list[str], what: str = "run",
           if_listed: tuple[str, ...] = ()) -> dict[str, str]:
    """Check that ``folder`` is complete and that each of ``names`` (and of
    ``if_listed``, when the manifest lists them) is the file its manifest
    recorded; returns the manifest.  A name of ``names`` the manifest does
    not list is refused too (it was not written by that run)."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    if manifest is None:
        raise HexcpgError(f"{folder} is not a complete hexcpg {what} folder (no {MANIFEST}: the run was "
                          "interrupted, or an older hexcpg wrote it); rerun it")
    for name in (*names, *(n for n in if_listed if n in manifest)):
        path = check_inside(folder, folder / name)
        if name not in manifest:
            raise HexcpgError(f"{path} is not listed in {folder}/{MANIFEST}: it does not belong to that run")
        try:
            digest = file_digest(path)
        except FileNotFoundError:
            raise HexcpgError(f"{path} is missing (listed in {folder}/{MANIFEST}); rerun the {what}") from None
        if digest != manifest[name]:
            raise HexcpgError(f"{path} was changed after the {what} wrote it (its SHA-256 differs from "
                              f"{MANIFEST}); rerun the {what}")
    return manifest


def commit(staged: Path, out: Path, files: list[str], known: tuple[str, ...]) -> None:
    """Move ``files`` from ``staged`` into ``out`` as one run: the manifest
    goes first, files of ``known`` (the command's outputs) that this run did
    not write are removed, the new ones are moved in, the manifest is
    written last.  Call it holding ``locked(out)``."""
    digests = {name: file_digest(staged / name) for name in files}
    (out / MANIFEST).unlink(missing_ok=True)  # from here on the folder is visibly incomplete
    for name in set(known) - set(files):
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (out / name).unlink()
    for name in files:
        os.replace(staged / name, out / name)  # a rename: a symlink at the target is replaced, not followed
    write_manifest(out, digests)


def update_manifest(folder: Path, names: list[str]) -> None:
    """Record the new digests of ``names`` rewritten in a complete folder."""
    manifest = read_manifest(folder) or {}
    manifest.update({name: file_digest(Path(folder) / name) for name in names})
    write_manifest(folder, manifest)


@contextlib.contextmanager
def rewriting(folder: Path, names: list[str]):
    """Rewrite ``names`` in a complete folder (analyze, view) under its lock:
    the manifest goes first, so the folder is visibly incomplete until the
    new digests are written after the block; ``names`` may be extended
    inside it."""
    folder = Path(folder)
    with locked(folder):
        manifest = read_manifest(folder) or {}
        (folder / MANIFEST).unlink(missing_ok=True)
        yield names
        write_manifest(folder, {**manifest, **{n: file_digest(folder / n) for n in names}})
