"""Output safety: no run overwrites data silently, and no file is left half written."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def prepare_out_dir(out: str | Path, *, force: bool = False) -> Path:
    """Create `out` for a run. A non-empty existing folder is refused unless force=True."""
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise FileExistsError(f"output path {str(p)!r} exists and is not a folder")
    if p.is_dir() and any(p.iterdir()) and not force:
        raise FileExistsError(
            f"output folder {str(p)!r} is not empty; choose another folder or pass force=True (--force)"
        )
    p.mkdir(parents=True, exist_ok=True)
    return p


def new_file_mode() -> int:
    """The mode a new file gets under the current umask (mkstemp's temporaries are 0600, which
    would leave every output readable by its owner only)."""
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write to a temporary file in the same folder, then rename over `path`.

    An interrupted run (Ctrl-C, crash) leaves either the old file or the new one, never a
    partial one; the temporary is removed on any exception.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, new_file_mode())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))
