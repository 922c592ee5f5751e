"""On-disk cache of the generated TPBVP functions (see ``_symbolic.py``).

The symbolic derivation and code generation take seconds; their product is a plain NumPy module
that depends only on the model source, the code generator and the sympy version, never on the
numeric parameters, Q or R (those are run-time arguments). It is stored as
``<cache dir>/tpbvp-<key>.py`` with a first line ``# sha256: <digest of the rest>``; an entry whose
digest, key or smoke evaluation does not check out is treated as corrupt and rebuilt.

Cache directory: ``$VPFLIP_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/vpflip``, else
``~/.cache/vpflip``.
"""

from __future__ import annotations

import hashlib
import logging
import os
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from types import CodeType
from typing import Callable, Optional, Union

import numpy as np

# _symbolic (and with it sympy, ~0.5 s to import) is imported only when a derivation is needed.
_SYMBOLIC_SOURCE = Path(__file__).with_name("_symbolic.py")
_N_ODE, _N_CONTROL = 24, 6

_LOG = logging.getLogger("vpflip.tpbvp")
_ENV_VAR = "VPFLIP_CACHE_DIR"
_MEMO: dict[tuple[str, str], "CompiledSystem"] = {}
_LOCK = threading.Lock()


@dataclass(frozen=True)
class CompiledSystem:
    """The numeric functions of the section-4 optimality system.

    Attributes:
        control_input: ``(y, p) -> (s,)`` with ``s = B(x)^T lambda`` (6,)+batch.
        ode: ``(y, u, p) -> (F,)``, eqs. 35-36 without the -Q x term, (24,)+batch.
        jacobians: ``(y, u, p) -> (dF_dy, dF_du, ds_dy)``, (24,24)+batch, (24,6)+batch, (6,24)+batch.
        key: the cache key (hex digest).
        path: the cache file, or None when the cache could not be written.
        source: where the functions came from this time: "memory", "disk" or "derived".
        derivation_time_s: wall time of the symbolic derivation and code generation [s]
            (0 when loaded from the cache).
    """

    control_input: Callable[..., tuple]
    ode: Callable[..., tuple]
    jacobians: Callable[..., tuple]
    key: str
    path: Optional[Path]
    source: str
    derivation_time_s: float


def default_cache_dir() -> Path:
    """``$VPFLIP_CACHE_DIR``, else ``$XDG_CACHE_HOME/vpflip``, else ``~/.cache/vpflip``."""
    env = os.environ.get(_ENV_VAR)
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "vpflip"


def cache_key() -> str:
    """Hash of everything the generated functions depend on.

    The bytes of ``_symbolic.py`` (the eq. 6 model mirrored from the C++ core, the Hamiltonian,
    the derivation and the code generator), the code-generation format, the sympy, vpflip and
    Python versions (the cache is source code compiled by this interpreter). Parameters, Q and R
    are run-time arguments and not part of it.
    """
    from vpflip import __version__

    sympy = sys.modules.get("sympy")
    if sympy is not None:
        sympy_version = sympy.__version__
    else:  # without importing it
        from importlib.metadata import version

        sympy_version = version("sympy")
    h = hashlib.sha256()
    h.update(_SYMBOLIC_SOURCE.read_bytes())  # includes its CODEGEN_FORMAT
    h.update(f"|sympy={sympy_version}|vpflip={__version__}|".encode())
    h.update(f"python={sys.version_info.major}.{sys.version_info.minor}".encode())
    return h.hexdigest()


def _digest(body: str) -> str:
    return hashlib.sha256(body.encode("utf-8")).hexdigest()


def _compile(body: str, key: str, filename: str) -> CompiledSystem:
    code: CodeType = compile(body, filename, "exec")
    namespace: dict = {}
    exec(code, namespace)  # noqa: S102 - our own generated, digest-checked source
    if namespace.get("KEY") != key:
        raise ValueError("cache entry was generated for another key")
    fns = [namespace.get(n) for n in ("control_input", "ode", "jacobians")]
    if not all(callable(f) for f in fns):
        raise ValueError("cache entry lacks a generated function")
    _smoke_test(fns[0], fns[1], fns[2])
    return CompiledSystem(control_input=fns[0], ode=fns[1], jacobians=fns[2], key=key, path=None,
                          source="", derivation_time_s=0.0)


def _smoke_test(control_input: Callable, ode: Callable, jacobians: Callable) -> None:
    """Evaluate once at a fixed point: shapes right and values finite, or ValueError."""
    y = np.linspace(0.1, 0.9, _N_ODE)[:, None]
    u = np.linspace(-0.5, 0.5, _N_CONTROL)[:, None]
    p = np.array([0.5, 9.81, 0.25, 0.25, 0.25, 5e-3, 5e-3, 9e-3])
    (s,) = control_input(y, p)
    (F,) = ode(y, u, p)
    A, Bu, Sy = jacobians(y, u, p)
    shapes = [(s.shape, (6, 1)), (F.shape, (24, 1)), (A.shape, (24, 24, 1)), (Bu.shape, (24, 6, 1)),
              (Sy.shape, (6, 24, 1))]
    for got, want in shapes:
        if got != want:
            raise ValueError(f"cache entry returns shape {got}, expected {want}")
    if not all(np.all(np.isfinite(a)) for a in (s, F, A, Bu, Sy)):
        raise ValueError("cache entry evaluates to non-finite values")


def _read_entry(path: Path, key: str) -> CompiledSystem:
    """Load and verify a cache file, or raise (OSError, ValueError, SyntaxError, ...)."""
    text = path.read_text(encoding="utf-8")
    first, _, body = text.partition("\n")
    prefix = "# sha256: "
    if not first.startswith(prefix) or first[len(prefix):].strip() != _digest(body):
        raise ValueError("digest mismatch")
    return _compile(body, key, str(path))


def _write_entry(path: Path, body: str) -> None:
    """Atomic write (temporary file + rename), so concurrent readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=str(path.parent))
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(f"# sha256: {_digest(body)}\n{body}")
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def load_compiled_system(*, cache_dir: Union[str, Path, None] = None,
                         use_memory: bool = True) -> CompiledSystem:
    """The compiled section-4 functions: from memory, else the disk cache, else derived anew.

    Args:
        cache_dir: cache folder; default ``default_cache_dir()``.
        use_memory: reuse functions already loaded in this process (same key and folder).

    A missing, stale or corrupt cache entry is (re)built and written back; a cache folder that
    cannot be written only costs the derivation next time (a warning is logged).
    """
    folder = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
    key = cache_key()
    memo_key = (key, str(folder.resolve()) if folder.exists() else str(folder))
    with _LOCK:
        if use_memory and memo_key in _MEMO:
            hit = _MEMO[memo_key]
            return CompiledSystem(hit.control_input, hit.ode, hit.jacobians, hit.key, hit.path,
                                  "memory", 0.0)
        path = folder / f"tpbvp-{key[:24]}.py"
        system: Optional[CompiledSystem] = None
        if path.exists():
            try:
                loaded = _read_entry(path, key)
                system = CompiledSystem(loaded.control_input, loaded.ode, loaded.jacobians, key, path,
                                        "disk", 0.0)
            except Exception as exc:  # corrupt or unreadable entry: rebuild below
                _LOG.warning("vpflip: TPBVP cache entry %s is unusable (%s); rebuilding", path, exc)
        if system is None:
            from vpflip.tpbvp import _symbolic

            t0 = time.perf_counter()
            body = _symbolic.generate_source(key)
            loaded = _compile(body, key, f"<vpflip tpbvp {key[:12]}>")  # noqa: state-slice (a hex digest)
            elapsed = time.perf_counter() - t0
            written: Optional[Path] = path
            try:
                _write_entry(path, body)
            except OSError as exc:
                _LOG.warning("vpflip: cannot write the TPBVP cache %s (%s)", path, exc)
                written = None
            system = CompiledSystem(loaded.control_input, loaded.ode, loaded.jacobians, key,
                                    written, "derived", elapsed)
        memo_key = (key, str(folder.resolve()) if folder.exists() else str(folder))
        _MEMO[memo_key] = system
        return system


def clear_memory_cache() -> None:
    """Forget the functions loaded in this process (the disk cache is untouched)."""
    with _LOCK:
        _MEMO.clear()
