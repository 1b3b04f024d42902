"""Content hashes and the on-disk cache of truth worlds.

A truth world (the propagated trajectory, its attitude and accelerations,
and the noise-free observables every Monte Carlo profile shares) depends
only on the problem's truth-side settings and the arc. It is propagated once
per such setting, kept in a per-process dictionary and in a cache folder
(``$SLINAV_CACHE``, default ``~/.cache/slinav_opt``) under the hash of what it
depends on, and reused across cells, runs, study workers and later studies.
Concurrent writers are serialized by a file lock; entries are written
atomically, so a killed process never leaves a half-written one.

Cache entries are Python pickles written by this package: the folder must
be the user's own (it is never shared with untrusted writers).
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import tempfile
from pathlib import Path

from . import __version__

FORMAT = 1  # bump when the pickled Truth layout changes
_MEMORY: dict[str, object] = {}


def digest(obj, n: int = 16) -> str:
    """Stable hex digest of a JSON-able object (sorted keys)."""
    text = json.dumps(obj, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:n]


def file_digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


# problem keys the truth world does not depend on (the estimators' side)
_NOT_TRUTH = ("name", "description", "filter", "initial_errors", "source_dir")
_NOT_TRUTH_TRACKING = ("range_sigma_m", "doppler_sigma_mps", "reduced_drop_passes", "score_from_pass")


def truth_key(problem, et_start_s: float, et_end_s: float) -> str:
    """Hash of everything a simulated truth world (and its noise-free observables) depends on."""
    d = problem.model_dump(mode="json")
    for k in _NOT_TRUTH:
        d.pop(k, None)
    for k in _NOT_TRUTH_TRACKING:
        d["tracking"].pop(k, None)
    files = [problem.resolve(problem.bennu.gravity_file)] + [problem.resolve(k) for k in problem.kernels]
    eph = problem.bennu.ephemeris
    if eph.source == "spk":
        files.append(problem.resolve(eph.spk_path))
    d["files"] = [file_digest(f) for f in files]
    d["arc_et_s"] = [round(et_start_s, 6), round(et_end_s, 6)]
    d["version"] = [__version__, FORMAT, _code_digest()]
    return digest(d, 24)


_TRUTH_MODULES = ("algebra", "attitude", "constants", "dynamics", "ephemeris", "forces", "frames", "media", "models", "tracking", "truth")
_CODE: list[str] = []


def _code_digest() -> str:
    """Hash of the modules a truth world is computed by: a changed model never reads a stale cache."""
    if not _CODE:
        here = Path(__file__).parent
        h = hashlib.sha256()
        for name in _TRUTH_MODULES:
            h.update((here / f"{name}.py").read_bytes())
        _CODE.append(h.hexdigest()[:16])
    return _CODE[0]


def default_dir() -> Path | None:
    """The cache folder: $SLINAV_CACHE (``off`` disables the disk cache), else ~/.cache/slinav_opt."""
    env = os.environ.get("SLINAV_CACHE")
    if env and env.lower() == "off":
        return None
    return Path(env) if env else Path.home() / ".cache" / "slinav_opt"


def cached(key: str, build, folder: Path | None = None, use_disk: bool = True):
    """The object stored under key: from memory, else from disk, else build() (then stored in both)."""
    if key in _MEMORY:
        return _MEMORY[key]
    folder = folder or default_dir()
    if not use_disk or folder is None:
        _MEMORY[key] = obj = build()
        return obj
    from filelock import FileLock

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{key}.pkl"
    with FileLock(str(path) + ".lock"):
        obj = _load(path)
        if obj is None:
            obj = build()
            _store(path, obj)
    _MEMORY[key] = obj
    return obj


def _load(path: Path):
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except FileNotFoundError:
        return None
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, ValueError):
        path.unlink(missing_ok=True)  # stale or foreign: rebuild
        return None


def _store(path: Path, obj) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(obj, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def clear_memory() -> None:
    _MEMORY.clear()
