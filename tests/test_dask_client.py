"""Every wait on a Dask scheduler is bounded, with a one-line error
(:mod:`drake_osprey.cli.dask_client`)."""

from __future__ import annotations

import socket
import threading
import time

import pytest

pytest.importorskip("distributed")

from drake_osprey.cli.dask_client import dask_executor  # noqa: E402


def _server(reply: bytes | None):
    """A TCP server on localhost that accepts and then sends ``reply`` (None: nothing)."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(4)
    held = []

    def serve():
        while True:
            try:
                conn, _ = listener.accept()
            except OSError:
                return
            held.append(conn)
            if reply is not None:
                try:
                    conn.sendall(reply)
                except OSError:
                    pass

    threading.Thread(target=serve, daemon=True).start()
    return listener, held


@pytest.mark.parametrize("reply", [None, b"\xff" * 64], ids=["silent", "garbage"])
@pytest.mark.slow
def test_a_peer_that_is_not_a_scheduler_is_a_one_line_error_in_time(reply):
    listener, held = _server(reply)
    address = f"tcp://127.0.0.1:{listener.getsockname()[1]}"
    start = time.monotonic()
    try:
        with pytest.raises(ValueError) as info:
            dask_executor(address, connect_timeout=2.0, worker_timeout=2.0)
    finally:
        listener.close()
        for conn in held:
            conn.close()
    assert time.monotonic() - start < 15.0
    message = str(info.value)
    assert message.startswith(f"--dask: cannot reach scheduler {address!r}: ")
    assert "\n" not in message


def test_a_scheduler_without_workers_is_a_one_line_error_in_time():
    from distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster:
        start = time.monotonic()
        with pytest.raises(ValueError) as info:
            dask_executor(cluster.scheduler_address, connect_timeout=10.0, worker_timeout=1.0)
        assert time.monotonic() - start < 15.0
    assert str(info.value).startswith(
        f"--dask: scheduler {cluster.scheduler_address!r} has no worker after 1 s"
    )
