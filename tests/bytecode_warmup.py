"""Before pytest-xdist starts its workers: the project's bytecode and the tests' assert-rewritten bytecode,
written once, on every core.

On a fresh clone none of it exists yet, and every worker (four on two cores) would compile the project and
rewrite every test module's asserts for itself: about 8 s of CPU each. pytest caches a rewritten module
beside its source (`__pycache__/*-pytest-*.pyc`, checked by the source's hash) and reads that cache before
rewriting, so writing it first is the same as the first worker having written it.

This uses pytest's own rewriting functions (`_pytest.assertion.rewrite`, private; the version is pinned by
requirements.lock). If they are not there or anything fails, nothing is written and each worker rewrites for
itself as before: slower, never different.
"""
from __future__ import annotations

import compileall
import multiprocessing
import os
import sys
from pathlib import Path

_CONFIG = None    # the controller's pytest config, inherited by the forked helpers


def modules_to_warm(paths) -> list[Path]:
    """The test modules and conftest.py files pytest will import from these arguments (files or folders)."""
    out: set[Path] = set()
    for arg in paths:
        p = Path(str(arg).split("::")[0]).resolve()
        if p.is_dir():
            out.update(f for f in p.rglob("*.py") if f.name == "conftest.py" or
                       (f.name.startswith("test_") and f.name.endswith(".py")))
        elif p.is_file() and p.suffix == ".py":
            out.add(p)
        for parent in (p if p.is_dir() else p.parent, *p.parents):   # the conftest.py files above them
            if (parent / "conftest.py").is_file():
                out.add(parent / "conftest.py")
    return sorted(out)


def _rewrite(paths: list[str]) -> int:
    from _pytest.assertion import rewrite

    state = _CONFIG.stash[rewrite.assertstate_key]
    written = 0
    for name in paths:
        if not name.endswith(".py"):
            compileall.compile_dir(name, quiet=2)       # the project's own modules (ordinary bytecode)
            continue
        fn = Path(name)
        cache = rewrite.get_cache_dir(fn)
        pyc = cache / (fn.name[:-3] + rewrite.PYC_TAIL)
        if rewrite._read_pyc(fn, pyc) is not None:
            continue
        if not rewrite.try_makedirs(cache):
            continue
        source_hash, co = rewrite._rewrite_test(fn, _CONFIG)
        written += bool(rewrite._write_pyc(state, co, source_hash, pyc))
    return written


def warm(config, paths, packages=()) -> int:
    """Rewrite `paths`' asserts into pytest's cache and compile `packages`, in one forked helper a core.

    Returns how many rewritten modules were written (0 when nothing was needed, or nothing could be).
    """
    global _CONFIG
    if sys.dont_write_bytecode:
        return 0
    try:
        from _pytest.assertion import rewrite

        for name in ("assertstate_key", "get_cache_dir", "PYC_TAIL", "_read_pyc", "try_makedirs",
                     "_rewrite_test", "_write_pyc"):
            getattr(rewrite, name)
        if rewrite.assertstate_key not in config.stash:    # --assert=plain: nothing is rewritten
            return 0
    except (ImportError, AttributeError):
        return 0
    work = [str(p) for p in packages] + [str(p) for p in paths]
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    chunks = [work[k::cores] for k in range(cores) if work[k::cores]]
    _CONFIG = config
    try:
        if len(chunks) < 2 or "fork" not in multiprocessing.get_all_start_methods():
            return sum(_rewrite(c) for c in chunks)
        with multiprocessing.get_context("fork").Pool(len(chunks)) as pool:
            return sum(pool.map(_rewrite, chunks))
    except Exception:      # a cache not written is only time: the workers rewrite for themselves
        return 0
    finally:
        _CONFIG = None
