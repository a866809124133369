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
