"""The Dask scheduler a study's runs go to (``--dask ADDRESS``): :func:`dask_executor`.

Every wait is bounded, with a one-line ``ValueError`` (exit 2) when it runs out: the
connection (an address that accepts TCP but never answers, or answers something that is
not a Dask scheduler) within :data:`CONNECT_TIMEOUT`, and the first worker within
:data:`WORKER_TIMEOUT` (a scheduler without workers would wait forever).
"""

from __future__ import annotations

import threading

__all__ = ["CONNECT_TIMEOUT", "WORKER_TIMEOUT", "dask_executor"]

#: seconds to connect to the scheduler (Dask's handshake included)
CONNECT_TIMEOUT = 30.0
#: seconds to wait for the scheduler's first worker
WORKER_TIMEOUT = 60.0


def _first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return text[0][:200] if text else type(err).__name__


def _connect(address: str, timeout: float):
    """A ``distributed.Client`` of ``address``, made in a daemon thread so that a peer
    that never answers cannot hold this process past ``timeout`` (s)."""
    import dask.config
    from distributed import Client

    outcome = {}

    def attempt():
        try:
            # Dask's own connect timeout and no retries: a failed attempt ends cleanly
            # instead of lingering on distributed's shared event loop
            settings = {
                "distributed.comm.timeouts.connect": f"{timeout}s",
                "distributed.comm.retry.count": 0,
            }
            with dask.config.set(settings):
                outcome["client"] = Client(address, timeout=timeout)
        except BaseException as err:  # any failure of the peer: reported below, one line
            outcome["error"] = err

    thread = threading.Thread(target=attempt, name="dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)
    if "client" in outcome:
        return outcome["client"]
    why = (
        _first_line(outcome["error"]) if "error" in outcome else f"no answer within {timeout:g} s"
    )
    raise ValueError(f"--dask: cannot reach scheduler {address!r}: {why}")


def dask_executor(
    address: str, connect_timeout: float = CONNECT_TIMEOUT, worker_timeout: float = WORKER_TIMEOUT
):
    """(executor, client) of the Dask scheduler at ``address`` once it has a worker;
    one-line ValueError when distributed is missing, the scheduler does not answer
    within ``connect_timeout`` s, or no worker joins within ``worker_timeout`` s."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise ValueError(
            "--dask: needs the distributed package (pip install distributed)"
        ) from None
    client = _connect(address, connect_timeout)
    try:
        client.wait_for_workers(1, timeout=worker_timeout)
    except BaseException as err:
        client.close()
        if isinstance(err, KeyboardInterrupt):
            raise
        raise ValueError(
            f"--dask: scheduler {address!r} has no worker after {worker_timeout:g} s "
            f"({_first_line(err)})"
        ) from None
    return client.get_executor(), client
