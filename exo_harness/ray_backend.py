"""The Ray backend of :func:`exo_harness.harness.run_many`: every run as a Ray task, on this machine
or on a cluster (``exo compare --backend ray``, ``exo sweep --backend ray``).

Ray is an optional dependency (``pip install 'exo-env[ray]'``); nothing here imports it before a
Ray run is asked for. A run is a task calling :func:`exo_harness.harness.run_one` with its
:class:`~exo_harness.harness.RunSpec`; each run builds its own environment and controller and resets
them with its own seed, so the records (everything but the wall-clock timings) are those of the
local backend, whichever node ran them. Results come back to the calling process as they finish
and go through the same ``on_result`` / ``progress`` callbacks as locally (traces are written as
the runs complete); an interrupt (Ctrl-C, SIGTERM, an error in a callback) cancels the runs still
queued or running (their workers are ended) and re-raises, as the local process pool does.

The runtime: :func:`ray_runtime` starts one (a new local runtime, or joins ``address``: ``auto``
for the cluster this machine belongs to, ``ray://HOST:10001`` for a remote one) for the duration of
a command, so that the several :func:`~exo_harness.harness.run_many` calls of a sweep share it. A Ray
runtime already initialised in this process is used as it is and left running. Without either,
:func:`run_on_ray` starts a local runtime for its runs and shuts it down after.

On a cluster every node needs the project installed (``pip install exo-env``, or the checkout
with ``pip install -e .``) in the same Python version, with the packages of any controller run
(``--controllers mypkg.module:...``), and the gait and configuration files the runs name at the
same paths: the tasks import the code from the node's environment (no ``runtime_env`` packaging).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

BACKENDS: tuple[str, ...] = ("local", "ray")
INSTALL_HINT = "pip install 'exo-env[ray]'"
POLL_S = 0.2  # ray.wait timeout [s]: the calling process handles Ctrl-C at least this often


class BackendUnavailableError(RuntimeError):
    """The backend asked for cannot be used here (Ray not installed); the message says how to fix it."""


def check_backend(backend: str) -> None:
    """``backend`` must be one of :data:`BACKENDS`; ``ray`` must be importable."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; valid backends: {', '.join(BACKENDS)}")
    if backend == "ray":
        require_ray()


def require_ray() -> Any:
    """The ``ray`` module, or :class:`BackendUnavailableError` saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise BackendUnavailableError(
            f"the Ray backend needs the 'ray' package ({exc.msg}); install it with {INSTALL_HINT} "
            "(in a source checkout: pip install '.[ray]')"
        ) from None
    return ray


def _default_address() -> str:
    """``$RAY_ADDRESS`` when set (a job submitted with ``ray job submit``), else a new local runtime."""
    return os.environ.get("RAY_ADDRESS") or "local"


@contextlib.contextmanager
def ray_runtime(address: str | None = None, num_cpus: int | None = None) -> Iterator[Any]:
    """``with ray_runtime(address):`` a Ray runtime for the runs inside the block.

    ``address``: None = ``$RAY_ADDRESS`` if set, else a new local runtime (``num_cpus``: its size,
    default this machine's CPUs); ``auto`` = the cluster this machine was started in with
    ``ray start``; ``HOST:PORT`` or ``ray://HOST:PORT`` = that cluster. A runtime already
    initialised in this process is used and left running; one started here is shut down on leaving
    the block. The caller's SIGTERM handler is kept (``ray.init`` replaces it)."""
    ray = require_ray()
    if ray.is_initialized():
        yield ray
        return
    address = address or _default_address()
    kwargs: dict[str, Any] = {"address": address, "log_to_driver": True}
    if address == "local":
        kwargs["include_dashboard"] = False  # nothing here uses it; it costs a process and a port
        if num_cpus is not None:
            kwargs["num_cpus"] = int(num_cpus)
    main = threading.current_thread() is threading.main_thread()
    sigterm = signal.getsignal(signal.SIGTERM) if main else None
    try:
        ray.init(**kwargs)
    except ConnectionError as exc:  # no cluster there: one line naming the address
        raise ConnectionError(f"Ray address {address!r}: {exc}") from None
    try:
        if main:
            signal.signal(signal.SIGTERM, sigterm)
        yield ray
    finally:
        ray.shutdown()


def _result(ray: Any, ref: Any, tag: str) -> Any:
    """The value of a finished task; a run's own error is raised as it was raised in the task
    (as the local process pool does), a failure of Ray (a worker or node lost) as a
    :class:`~exo_harness.harness.RunError` naming the run."""
    from exo_harness.run_errors import RunError

    try:
        return ray.get(ref)
    except ray.exceptions.RayTaskError as exc:
        cause = getattr(exc, "cause", None)
        if isinstance(cause, Exception):
            raise cause from exc
        raise RunError(f"run {tag}: {exc}") from exc
    except ray.exceptions.RayError as exc:
        raise RunError(f"run {tag}: the Ray task failed: {type(exc).__name__}: {exc}") from exc


def run_on_ray(
    run: Callable[[Any], Any],
    specs: Sequence[Any],
    jobs: int | None,
    finished: Callable[[int, Any, int], None],
) -> None:
    """``run(spec)`` for every spec as a Ray task (one CPU each); ``finished(index, outcome,
    done)`` is called in this process as each one completes. ``jobs``: at most this many tasks
    submitted at a time (None: all of them, Ray schedules them on the cluster's CPUs). ``run``
    must be importable by name on the workers (a module-level function of an installed package).
    The first failing run cancels the rest and raises; so does an interrupt."""
    if jobs is not None and jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    with ray_runtime() as ray:
        remote = ray.remote(num_cpus=1)(run)
        limit = len(specs) if jobs is None else min(int(jobs), len(specs))
        pending: dict[Any, int] = {}
        queued = iter(range(len(specs)))

        def submit(n: int) -> None:
            if n < 1:
                return
            for i in queued:
                pending[remote.remote(specs[i])] = i
                n -= 1
                if n == 0:
                    break

        done = 0
        try:
            submit(limit)
            while pending:
                refs = list(pending)
                ready, rest = ray.wait(refs, num_returns=1, timeout=POLL_S)
                if not ready:
                    continue
                if rest:  # collect every run finished meanwhile in one call
                    more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
                    ready += more
                for ref in ready:
                    i = pending.pop(ref)
                    outcome = _result(ray, ref, specs[i].tag)
                    done += 1
                    finished(i, outcome, done)
                submit(len(ready))
        except BaseException:
            cancel(ray, list(pending))
            raise


def cancel(ray: Any, refs: Sequence[Any], timeout_s: float = 10.0) -> None:
    """Cancel the tasks of ``refs`` and wait up to ``timeout_s`` for them to stop, so that the
    runtime is idle when the command returns. A queued task is dropped; the worker of a running
    one is ended (a polite cancel reaches Python only between two bytecodes, not inside a solver's
    or a compiled loop's call). A cancel that arrives while Ray is handing a task to a worker can
    be lost, so the tasks still unfinished are cancelled again at every poll."""
    left = list(refs)
    deadline = time.monotonic() + timeout_s
    with contextlib.suppress(Exception):
        while left and time.monotonic() < deadline:
            for ref in left:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)
            _, left = ray.wait(left, num_returns=len(left), timeout=POLL_S)


# ------------------------------------------------------------------------------ command line
def add_backend_arguments(parser: Any) -> None:
    """``--backend`` and ``--ray-address`` of ``exo compare`` and ``exo sweep``."""
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="local",
        help="where the runs execute: 'local' = worker processes of this machine (default); 'ray' = Ray tasks "
        f"on a new local Ray runtime or on the cluster of --ray-address (needs {INSTALL_HINT}; every node needs "
        "this package installed). The results are the same, only the wall-clock timings differ",
    )
    parser.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDRESS",
        help="with --backend ray: the cluster to run on: 'auto' (the one this machine joined with `ray start`), "
        "HOST:PORT or ray://HOST:10001 (default: $RAY_ADDRESS if set, else a new local runtime)",
    )


def backend_runtime(backend: str, address: str | None = None) -> contextlib.AbstractContextManager[Any]:
    """The runtime a command's runs need: for ``ray`` :func:`ray_runtime` (``address``), for
    ``local`` nothing. Fails before any run if Ray is missing or ``address`` is given for ``local``."""
    check_backend(backend)
    if backend != "ray":
        if address is not None:
            raise ValueError("--ray-address is for --backend ray")
        return contextlib.nullcontext()
    return ray_runtime(address)
