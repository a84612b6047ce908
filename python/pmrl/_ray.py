"""Ray as an engine: run one function over many argument tuples as Ray tasks.

Ray is an optional extra (``pip install 'pmrl[ray]'``); this module imports it only when a task
runs, so ``import pmrl`` never needs it. :func:`run_tasks` either joins the cluster at
``address`` or starts a private local one that is safe by default:

- every Ray process binds the loopback address only. Ray on Linux takes the machine's outward
  address as the node's address even when asked for ``127.0.0.1``; the switch that makes it use
  loopback is ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, which must be set before ``ray`` is
  imported (Ray reads it at import). After the start the node's address is checked, and a
  cluster reachable from outside is shut down with an error;
- no dashboard (``include_dashboard=False``), and usage statistics off
  (``RAY_USAGE_STATS_ENABLED=0`` unless the user's environment says otherwise);
- a small object store (:data:`LOCAL_OBJECT_STORE_BYTES`): tasks return small summaries.

With ``address`` the user's cluster is used as it is configured, and nothing is started. Ray
also turns a loopback address into the machine's outward one before it connects, so an address
on loopback (a cluster of this machine bound to ``127.0.0.1``) gets the same switch. A Ray
connection already made by the caller (``ray.init`` before) is used and left open.
"""

from __future__ import annotations

import contextlib
import ipaddress
import logging
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from types import ModuleType
from typing import Any, TypeVar

INSTALL_HINT = "Ray is not installed: pip install 'pmrl[ray]'"

LOCAL_OBJECT_STORE_BYTES = 128 * 1024 * 1024
"""Object store of a local cluster [bytes]: results are summaries of a few kB each, and Ray's
default (30 % of the memory, in shared memory) would reserve gigabytes for nothing."""

_LOOPBACK_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
_USAGE_STATS_ENV = "RAY_USAGE_STATS_ENABLED"

Result = TypeVar("Result")


def import_ray(*, loopback: bool) -> ModuleType:
    """The ``ray`` module, imported to use a cluster on ``loopback`` only or any cluster."""
    if loopback and "ray" not in sys.modules:
        os.environ[_LOOPBACK_ENV] = "0"
    try:
        import ray
    except ImportError:
        raise ImportError(INSTALL_HINT) from None
    return ray


def run_tasks(
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    *,
    address: str | None = None,
    num_cpus: int | None = None,
    retries: int = 0,
    on_result: Callable[[int, Result], None] | None = None,
) -> list[Result]:
    """``function(*args)`` for every tuple of ``arguments``, each a Ray task of one CPU.

    ``function`` must be importable by the workers (a module-level function of an installed
    package). ``address`` joins a running cluster; None starts a local one of ``num_cpus``
    CPUs (default: the machine's cores) for the duration of the call. A task whose worker
    dies is run again up to ``retries`` times. ``on_result(index, result)`` is called in the
    order tasks finish. Returns the results in the order of ``arguments``; the first task
    that raises stops the others and its error is raised.
    """
    if num_cpus is not None and num_cpus < 1:
        raise ValueError(f"num_cpus = {num_cpus!r}: expected at least 1 CPU")
    if retries < 0:
        raise ValueError(f"retries = {retries!r}: expected an integer >= 0")
    with _connected(address, num_cpus) as ray:
        task = ray.remote(num_cpus=1, max_retries=retries)(function)
        pending = {task.remote(*args): index for index, args in enumerate(arguments)}
        results: dict[int, Result] = {}
        try:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                index = pending.pop(ready[0])
                results[index] = ray.get(ready[0])
                if on_result is not None:
                    on_result(index, results[index])
        finally:
            for reference in pending:
                ray.cancel(reference, force=True)
    return [results[index] for index in range(len(arguments))]


@contextlib.contextmanager
def _connected(address: str | None, num_cpus: int | None) -> Iterator[ModuleType]:
    ray = import_ray(loopback=address is None or on_loopback(address))
    if ray.is_initialized():
        yield ray
        return
    if address is None:
        os.environ.setdefault(_USAGE_STATS_ENV, "0")
        ray.init(
            address="local",  # a new cluster, whatever RAY_ADDRESS says
            num_cpus=(os.cpu_count() or 1) if num_cpus is None else num_cpus,
            object_store_memory=LOCAL_OBJECT_STORE_BYTES,
            include_dashboard=False,
            logging_level=logging.WARNING,
        )
        try:
            _require_loopback(ray)
        except BaseException:
            ray.shutdown()
            raise
    else:
        ray.init(address=address, logging_level=logging.WARNING)
    try:
        yield ray
    finally:
        ray.shutdown()


def on_loopback(address: str) -> bool:
    """Whether a Ray address (``host:port``, ``ray://host:port``) names this machine's loopback."""
    host = address.split("://", 1)[-1].rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _require_loopback(ray: ModuleType) -> None:
    """Refuse a local cluster whose node is reachable from other machines."""
    addresses = {node["NodeManagerAddress"] for node in ray.nodes()}
    outward = sorted(a for a in addresses if not ipaddress.ip_address(a).is_loopback)
    if outward:
        raise RuntimeError(
            f"the local Ray cluster listens on {outward}, not on loopback only: set "
            f"{_LOOPBACK_ENV}=0 before anything imports ray, or pass an address to use a "
            "cluster of your own"
        )
