"""Sweeps on a Dask cluster (dask.distributed), in chunks.

Each task sends a small picklable description, :class:`drivetrain.sweep.kernel.SweepSpec`
(model name, vehicle parameters, gear), the settings and one chunk of parameter
values; the worker rebuilds the model, loads the compiled kernel (from numba's disk
cache once it has been compiled on that machine) and calls the batch integrator.
Compiled objects never travel.
"""

from __future__ import annotations

import socket
import struct
import time
import uuid
from collections.abc import Callable, Sequence

import numpy as np

from drivetrain.errors import DrivetrainError, SimulationError
from drivetrain.sweep.kernel import SweepSettings, SweepSpec, evaluate_spec_chunk

__all__ = ["run_chunks_on_cluster", "connect", "CONNECT_TIMEOUT"]


#: Time [s] allowed for reaching a scheduler: the TCP connection, its handshake and the
#: client's start, together.
CONNECT_TIMEOUT = 10.0
# A Dask scheduler sends its handshake (a message of about 60 bytes, led by its byte
# count) as soon as it accepts a connection; a peer that sends nothing in this time,
# or something else first, is not one.
_HANDSHAKE_WAIT = 5.0
_MAX_HANDSHAKE_BYTES = 1 << 16
# schemes carried over TCP: their port can be probed with a plain socket
_TCP_SCHEMES = ("tcp", "tls", "ws", "wss")


def _unreachable(address: str, why: str) -> SimulationError:
    return SimulationError(f"cannot connect to the Dask scheduler at {address!r}: {why}")


def _split(address: str) -> tuple[str, str, int]:
    """(scheme, host, port) of ``[scheme://]host[:port]`` (tcp and port 8786 by default).

    Parsed here rather than by distributed, so that a dead address fails before
    the few seconds of importing it.
    """
    scheme, sep, loc = address.partition("://")
    if not sep:
        scheme, loc = "tcp", address
    if loc.startswith("["):  # [IPv6]:port
        host, _, rest = loc[1:].partition("]")
        port = rest[1:] if rest.startswith(":") else ""
    elif loc.count(":") == 1:
        host, _, port = loc.partition(":")
    else:
        host, port = loc, ""
    if not host:
        raise _unreachable(address, "no host name (expected e.g. tcp://host:8786)")
    try:
        number = int(port) if port else 8786
    except ValueError:
        raise _unreachable(address, f"port {port!r} is not a number") from None
    if not 0 < number < 65536:
        raise _unreachable(address, f"port {number} is not in 1-65535")
    return scheme, host, number


def _probe(address: str, scheme: str, host: str, port: int, deadline: float) -> None:
    """Check that a Dask scheduler answers at `address` before a client is opened.

    distributed's own connection retries a refused port until its timeout, and
    reads the peer's first message without a time limit, trusting its leading byte
    count: a silent peer stalls it for ever, a banner makes it allocate a buffer of
    exabytes.  A plain socket with a timeout fails fast on a refused port; on
    ``tcp://`` the first eight bytes the peer sends must be the byte count of a
    small message (a TLS or WebSocket server waits for the client to speak first,
    so only the connection is checked there).
    """
    wait = min(_HANDSHAKE_WAIT, max(deadline - time.monotonic(), 0.1))
    try:
        sock = socket.create_connection((host, port), timeout=wait)
    except ConnectionRefusedError:
        raise _unreachable(address, "connection refused (is a scheduler running there?)") from None
    except TimeoutError:
        raise _unreachable(address, f"no answer within {wait:.0f} s") from None
    except OSError as exc:
        raise _unreachable(address, exc.strerror or str(exc)) from None
    with sock:
        if scheme != "tcp":
            return
        first = b""
        end = time.monotonic() + min(_HANDSHAKE_WAIT, max(deadline - time.monotonic(), 0.1))
        try:
            while len(first) < 8:
                sock.settimeout(max(end - time.monotonic(), 0.01))
                chunk = sock.recv(8 - len(first))
                if not chunk:
                    raise _unreachable(
                        address, "the peer closed the connection without a Dask handshake"
                    )
                first += chunk
        except TimeoutError:
            raise _unreachable(
                address,
                f"the peer accepted the connection but sent no Dask handshake within "
                f"{_HANDSHAKE_WAIT:.0f} s (is it a Dask scheduler?)",
            ) from None
        except OSError as exc:
            raise _unreachable(address, exc.strerror or str(exc)) from None
    (size,) = struct.unpack("Q", first)
    if not 0 < size <= _MAX_HANDSHAKE_BYTES:
        raise _unreachable(
            address, f"the peer sent {first!r}, not a Dask handshake (is it a Dask scheduler?)"
        )


def connect(scheduler):
    """A ``distributed.Client`` for a scheduler address or an existing client.

    Reaching the scheduler takes at most :data:`CONNECT_TIMEOUT` seconds (besides
    importing distributed): a refused port fails at once, and a service that is not
    a Dask scheduler (one that sends a banner, or nothing, such as a web server) is
    rejected before a client is opened.

    Returns
    -------
    (client, owned) : tuple
        `owned` is True when the client was opened here (and must be closed).

    Raises
    ------
    SimulationError
        If dask.distributed is missing or the scheduler cannot be reached.
    """
    start = time.monotonic()
    address = scheduler.strip() if isinstance(scheduler, str) else ""
    if address:
        scheme, host, port = _split(address)
        if scheme in _TCP_SCHEMES:
            _probe(address, scheme, host, port, start + CONNECT_TIMEOUT)
    spent = time.monotonic() - start
    try:
        import dask
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - in the sweep extra
        raise SimulationError(
            "a sweep on a cluster needs dask.distributed: pip install 'drivetrain[sweep]'"
        ) from exc
    if isinstance(scheduler, Client):
        return scheduler, False
    if not address:
        raise SimulationError(
            f"scheduler = {scheduler!r}: expected an address such as tcp://host:8786 or a "
            "distributed.Client"
        )
    try:
        from distributed.comm.registry import backends

        known = sorted(backends)
    except ImportError:  # pragma: no cover - registry moved
        known = None
    # Client() with an unknown scheme fails only after leaving a half-built client
    # behind whose cleanup blocks the interpreter's exit for 40 s.
    if known is not None and scheme not in known:
        raise SimulationError(
            f"scheduler address {address!r}: unknown scheme {scheme!r}; known: "
            f"{', '.join(known)} (e.g. tcp://host:8786)"
        )
    left = max(CONNECT_TIMEOUT - spent, 1.0)  # importing distributed does not count
    try:
        with dask.config.set({"distributed.comm.timeouts.connect": f"{left:.3f}s"}):
            return Client(address, timeout=f"{left:.3f}s", set_as_default=False), True
    except (OSError, TimeoutError, ValueError) as exc:
        raise _unreachable(address, str(exc)) from exc


def run_chunks_on_cluster(
    scheduler,
    spec: SweepSpec,
    names: Sequence[str],
    chunks: Sequence[tuple[np.ndarray, Sequence[int]]],
    settings: SweepSettings,
    worker_threads: int = 1,
    on_chunk: Callable[[int], None] | None = None,
) -> list[dict]:
    """Evaluate chunks of variants on a cluster.

    Parameters
    ----------
    scheduler : str or distributed.Client
        Scheduler address (``tcp://host:8786``) or a connected client.
    spec : SweepSpec
        Model to rebuild on the workers.
    names : sequence of str
        Varied parameters.
    chunks : sequence of (values, keep)
        Parameter values (n, len(names)) of each chunk and the indices in the chunk
        of the variants with full time histories.
    settings : SweepSettings
    worker_threads : int
        numba threads per task (Dask runs one task per worker thread).
    on_chunk : callable, optional
        Called with the number of variants of each finished chunk (progress).

    Returns
    -------
    list of dict
        The chunk results of :meth:`drivetrain.sweep.kernel.SweepKernel.evaluate`,
        in chunk order.
    """
    client, owned = connect(scheduler)  # first: a dead address fails before the import
    from distributed import as_completed

    try:
        [spec_future] = client.scatter([spec], broadcast=True)
        tag = uuid.uuid4().hex[:12]
        futures = []
        for k, (values, keep) in enumerate(chunks):
            fut = client.submit(
                evaluate_spec_chunk,
                spec_future,
                tuple(names),
                np.ascontiguousarray(values),
                settings,
                tuple(int(i) for i in keep),
                worker_threads,
                key=f"drivetrain-sweep-{tag}-{k}",
                pure=False,
            )
            futures.append(fut)
        index = {f.key: k for k, f in enumerate(futures)}
        results: list = [None] * len(futures)
        try:
            with client.as_current():
                done = as_completed(futures)
            for fut in done:
                k = index[fut.key]
                results[k] = fut.result()
                if on_chunk is not None:
                    on_chunk(len(chunks[k][0]))
        except Exception as exc:
            for f in futures:
                f.cancel()
            if isinstance(exc, DrivetrainError):
                raise
            raise SimulationError(f"a sweep chunk failed on the cluster: {exc}") from exc
        return results
    finally:
        if owned:
            client.close()
