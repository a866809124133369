"""Where a long ensemble runs (``--scheduler``, ``--worker-timeout``) and whether it shows progress
(``--quiet``)."""

from __future__ import annotations

from contextlib import contextmanager


@contextmanager
def client_of(args):
    """The Dask client of ``--scheduler`` (a local cluster is started here and closed afterwards), or None."""
    if args.scheduler is None:
        yield None
        return
    from ..uncertainty.distributed import check_worker_timeout, connect, parse_scheduler

    parse_scheduler(args.scheduler, "--scheduler")  # a usage error before anything starts
    timeout = check_worker_timeout(args.worker_timeout, "--worker-timeout")
    with connect(args.scheduler, name="--scheduler", worker_timeout=timeout, timeout_name="--worker-timeout") as client:
        yield client


def progress_of(args) -> bool | None:
    """The ``progress`` argument of the drivers: never with ``--quiet``, else automatic."""
    return False if args.quiet else None


def compile_first_use(args) -> None:
    """The kernels ``make reproduce`` leaves to the command's first use, compiled now with a line saying so
    (:func:`polevault.warm.compile_first_use`): after the command has checked its arguments and outputs, so
    that a refused run is refused at once, not after a compile of half a minute."""
    from ..warm import compile_first_use as compile_now

    compile_now(args.command, f"polevault {args.command}", getattr(args, "quiet", False), getattr(args, "method", None))
