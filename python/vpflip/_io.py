"""Output safety: no run overwrites data silently, and no file is left half written."""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

#: The temporaries of atomic_write_bytes: ".<name>.<mkstemp's 8 characters>.tmp".
_TEMPORARY = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp$")


def check_out_dir(out: str | Path, *, force: bool = False) -> Path:
    """Refuse `out` as prepare_out_dir would (FileExistsError), without creating anything: a
    command checks its folder before it runs and creates it once there is something to write."""
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise FileExistsError(f"output path {str(p)!r} exists and is not a folder")
    if p.is_dir() and any(p.iterdir()) and not force:
        raise FileExistsError(
            f"output folder {str(p)!r} is not empty; choose another folder or pass force=True (--force)"
        )
    return p


def prepare_out_dir(out: str | Path, *, force: bool = False) -> Path:
    """Create `out` for a run. A non-empty existing folder is refused unless force=True; when
    forced, the temporaries a killed run left in it (and its subfolders) are removed."""
    p = check_out_dir(out, force=force)
    p.mkdir(parents=True, exist_ok=True)
    if force:
        remove_temporaries(p)
    return p


def remove_temporaries(folder: Path) -> list[Path]:
    """Remove the temporaries of atomic_write_bytes under `folder` (left by a run killed in the
    middle of a write: SIGKILL, power loss); returns them."""
    stale = [f for f in folder.rglob(".*.tmp") if f.is_file() and _TEMPORARY.match(f.name)]
    for f in stale:
        f.unlink(missing_ok=True)
    return stale


def new_file_mode() -> int:
    """The mode a new file gets under the current umask (mkstemp's temporaries are 0600, which
    would leave every output readable by its owner only)."""
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write to a temporary file in the same folder, then rename over `path`.

    An interrupted run (Ctrl-C, crash) leaves either the old file or the new one, never a
    partial one; the temporary is removed on any exception (a SIGKILL leaves it: a rerun with
    force removes it, see prepare_out_dir). An OSError (a full disk, a folder that may not be
    written) names `path`, not the temporary.
    """
    p = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    except OSError as e:
        raise _naming(e, p) from e
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, new_file_mode())
        os.replace(tmp, p)
    except BaseException as e:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(e, OSError):
            raise _naming(e, p) from e
        raise


def _naming(e: OSError, path: Path) -> OSError:
    """The same error (its errno picks the subclass: PermissionError, ...) about `path`."""
    return OSError(e.errno, e.strerror or str(e), str(path)) if e.errno is not None else e


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))
