"""Compile a kernel ahead in a forked child while the parent works: a second core for a cold cache.

Numba compiles single-threaded.  On a cold cache a forked child can compile one kernel (and write it to
the disk cache) while the parent compiles and runs its own; the parent then loads the child's kernel
from the cache.  What to compile is the caller's: each kernel keeps its own compile list beside it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Callable, Iterator


def cache_is_cold(kernel) -> bool:
    """True when ``kernel`` is neither compiled in this process nor in its (writable) disk cache."""
    cache = getattr(kernel, "_cache", None)
    cache_file = getattr(cache, "_cache_file", None)
    index = getattr(cache_file, "_index_path", None)
    return not kernel.signatures and index is not None and not os.path.exists(index)


def numba_pool_launched() -> bool:
    """True once a Numba parallel region has started its native (OpenMP, TBB or workqueue) threads."""
    from numba.np.ufunc import parallel

    return bool(getattr(parallel, "_is_initialized", True))  # unknown (another Numba): assume launched


def load_compiler() -> None:
    """Load Numba's typing and lowering registries (some 200 modules, about 0.3 s, on a process's first
    compilation): before a fork, the child inherits them instead of loading them again."""
    from numba.core.registry import cpu_target

    cpu_target.typing_context.refresh()
    cpu_target.target_context.refresh()


def fork_to_compile(compile_them: Callable[[], object], cold_kernel) -> int | None:
    """Fork a child that runs ``compile_them`` (filling the disk cache) and leaves; its pid, or None when
    no child can help: without ``os.fork``, with other threads running (a forked child gets only the
    calling thread; Numba's native thread pool counts), or when ``cold_kernel`` is compiled already or
    has no writable cache to hand over.  The caller runs its own work, then waits for the pid."""
    if not (
        hasattr(os, "fork")
        and threading.active_count() == 1
        and not numba_pool_launched()
        and cache_is_cold(cold_kernel)
    ):
        return None
    load_compiler()
    pid = os.fork()
    if pid == 0:  # the child: compile, write the cache, leave without running the parent's exit handlers
        code = 1
        try:
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            os.dup2(null, 2)
            compile_them()
            code = 0
        finally:
            os._exit(code)
    return pid


def reap_child(pid: int, stop: bool = False) -> None:
    """Wait for the compiling child ``pid`` of :func:`fork_to_compile`; with ``stop`` (the parent leaves
    on an exception: Ctrl-C) kill it first, and so when an interrupt comes while waiting.  Killing it
    is safe: Numba writes each cache file under a temporary name and renames it whole."""
    if stop:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:  # reaped already
        pass
    except BaseException:  # interrupted while waiting: the child goes too
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)
        raise


@contextlib.contextmanager
def ahead(compile_them: Callable[[], object], cold_kernel, before: Callable[[], None] | None = None) -> Iterator[None]:
    """Run the body while a forked child runs ``compile_them`` (:func:`fork_to_compile`), then wait for the
    child; with ``before``, the parent runs it first, only when a child compiles.  Does nothing more than
    the body on a warm cache, when the functions compile in memory (no cache to hand over), without
    ``os.fork`` or with other threads running (a forked child gets only the calling thread), Numba's
    native thread pool included.  On an exception (Ctrl-C) the child is killed, not waited for."""
    pid = fork_to_compile(compile_them, cold_kernel)
    if pid is None:
        yield
        return
    done = False
    try:
        if before is not None:
            before()
        yield
        done = True
    finally:
        reap_child(pid, stop=not done)  # whatever the child's outcome, the kernel then loads or compiles here
