"""All-or-nothing outputs: within `with outputs():`, every file that output.write_atomically
writes (PNG, AOVs, JSON, figure, animation frames) goes to a temporary name next to its
target and is renamed into place only when the whole block succeeded. A run that fails
leaves every existing output as it was and no new file or folder behind.

OS errors on output paths become one InputError line naming the path and the reason."""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError

_active: list[Stage] = []  # the innermost stage is the last


def cannot_write(path, exc: OSError) -> InputError:
    reason = exc.strerror or type(exc).__name__
    return InputError(f"cannot write {path}: {reason[0].lower() + reason[1:]}")


def check_target(path: str | Path) -> None:
    """Fail now, before anything is rendered, where `path` cannot become a file: its folder
    is a file, cannot be made or written, or the name is too long; `path` is a directory."""
    path = Path(path)
    try:
        if path.is_dir():
            raise IsADirectoryError(21, "it is a directory")
        folder = path.parent
        while not folder.exists():  # the nearest existing folder must be writable
            if folder == folder.parent:
                break
            folder = folder.parent
        if not folder.is_dir():
            raise NotADirectoryError(20, f"{folder} is not a directory")
        if len(os.fsencode(path.name)) > os.pathconf(folder, "PC_NAME_MAX"):
            raise OSError(36, "File name too long")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise PermissionError(13, "Permission denied")
    except OSError as exc:
        raise cannot_write(path, exc) from None


class Stage:
    """Temporary files waiting to be renamed onto their targets, and the folders made."""

    def __init__(self):
        self.files: list[tuple[str, Path]] = []  # (temporary name, target)
        self.folders: list[Path] = []  # made for this run, parents first

    def _make_folder(self, folder: Path) -> None:
        missing = []
        while not folder.exists():
            missing.append(folder)
            folder = folder.parent
        for f in reversed(missing):
            f.mkdir()
            self.folders.append(f)

    def temporary(self, path: Path) -> str:
        """A new temporary file in `path`'s folder (made if missing), renamed onto `path`
        at commit()."""
        check_target(path)
        try:
            self._make_folder(path.parent)
            fd, tmp = tempfile.mkstemp(
                dir=path.parent, prefix=".lpv-", suffix=path.suffix[:16]
            )  # np.save wants its .npy
        except OSError as exc:
            raise cannot_write(path, exc) from None
        os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a normal file is what users expect
        self.files.append((tmp, path))
        return tmp

    def commit(self) -> None:
        """Rename every file into place; if one rename fails, the targets replaced so far
        get their old contents back (kept as hard links until all are in)."""
        for _, target in self.files:
            check_target(target)  # made a directory, or unwritable, since it was staged
        backups, done = [], []
        try:
            for tmp, target in self.files:
                backup = None
                if target.exists():
                    backup = f"{tmp}.old"
                    try:
                        os.link(target, backup)
                    except OSError:  # a file system without hard links
                        shutil.copyfile(target, backup)
                backups.append((backup, target))
                os.replace(tmp, target)
                done.append(target)
        except OSError as exc:
            for (backup, target), _ in zip(backups, done):
                if backup is not None:
                    os.replace(backup, target)
                else:
                    os.unlink(target)
            raise cannot_write(target, exc) from None
        finally:
            for backup, _ in backups:
                if backup is not None and os.path.exists(backup):
                    os.unlink(backup)

    def abort(self) -> None:
        """Remove the temporary files and the folders made for them."""
        for tmp, _ in self.files:
            if os.path.exists(tmp):
                os.unlink(tmp)
        for folder in reversed(self.folders):
            try:
                folder.rmdir()
            except OSError:
                pass  # something else was put there meanwhile: it stays
        self.files.clear()


def current() -> Stage | None:
    return _active[-1] if _active else None


@contextmanager
def outputs():
    """Stage every output written in the block; rename them all into place at its end, or,
    if it raised, none of them."""
    stage = Stage()
    _active.append(stage)
    try:
        yield stage
        stage.commit()
    except BaseException:
        stage.abort()
        raise
    finally:
        _active.remove(stage)
