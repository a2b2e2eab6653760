"""Worker processes of the training envs: an object hosted in a process, driven over a pipe.

:class:`Worker` starts a process that builds ``factory(**kwargs)`` (a
:class:`~training.vec_matches.MatchGroup`, or the opponents of
:mod:`training.opponent_host`) and then runs the commands ``(method, args)`` it is sent
(:func:`worker_loop`): every answer is ``("ok", result)`` or ``("error", traceback
text)``, raised in the parent as a ``RuntimeError`` that carries the worker's traceback.
``send`` and ``receive`` are separate, so the parent can work while a worker computes.

This module imports neither torch nor SB3 (a worker starts fast).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import traceback
from collections.abc import Callable
from typing import Any


def context(start_method: str | None = None) -> Any:
    """The multiprocessing context of the workers: ``start_method``, else
    ``"forkserver"`` where available, else ``"spawn"`` (never ``fork``: the parent may
    hold torch threads)."""
    return mp.get_context(
        start_method
        or ("forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn")
    )


class Worker:
    """One worker process hosting ``factory(**kwargs)`` (module docs).

    Args:
        ctx: the multiprocessing context (:func:`context`).
        factory: a picklable callable (a class) that builds the hosted object.
        kwargs: its keyword arguments (picklable).

    Raises:
        RuntimeError: the object could not be built (the worker's traceback).
    """

    def __init__(
        self, ctx: Any, factory: Callable[..., Any], kwargs: dict[str, Any]
    ) -> None:
        self.remote, work_remote = ctx.Pipe()
        self.process = ctx.Process(
            target=worker_loop,
            args=(work_remote, self.remote, factory, kwargs),
            daemon=True,
        )
        self.process.start()
        work_remote.close()
        self.receive()  # the object is built (or its error is raised here)

    def send(self, cmd: str, *args: Any) -> None:
        """Ask the worker to run ``cmd(*args)``; its answer is read by :meth:`receive`."""
        self.remote.send((cmd, args))

    def receive(self) -> Any:
        """The answer to the oldest command sent (waits for it).

        Raises:
            RuntimeError: the command failed in the worker, or the worker died.
        """
        try:
            status, value = self.remote.recv()
        except EOFError:
            raise RuntimeError(
                "a training worker process died (exit code "
                f"{self.process.exitcode}); with the forkserver/spawn start methods the "
                "main script must guard its code with 'if __name__ == \"__main__\":'"
            ) from None
        if status == "error":
            raise RuntimeError(f"a training worker failed:\n{value}")
        return value

    def call(self, cmd: str, *args: Any) -> Any:
        """Run ``cmd(*args)`` in the worker and return its result."""
        self.send(cmd, *args)
        return self.receive()

    def close(self) -> None:
        """End the worker (its ``close`` is called), waiting up to 5 s before
        terminating it."""
        try:
            self.call("close")
        except (BrokenPipeError, EOFError, OSError, RuntimeError):
            pass
        self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.terminate()


def worker_loop(
    remote: Any,
    parent_remote: Any,
    factory: Callable[..., Any],
    kwargs: dict[str, Any],
) -> None:
    """A worker process: build ``factory(**kwargs)`` and run the commands sent over
    ``remote`` (module docs); ``("close", ())`` calls the object's ``close`` and ends
    the loop."""
    parent_remote.close()
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # an sb3: opponent predicts on one thread
    hosted = None
    try:
        hosted = factory(**kwargs)
        remote.send(("ok", None))
        while True:
            try:
                cmd, args = remote.recv()
            except EOFError:  # the parent is gone
                break
            if cmd == "close":
                hosted.close()
                remote.send(("ok", None))
                break
            try:
                remote.send(("ok", getattr(hosted, cmd)(*args)))
            except Exception:  # noqa: BLE001 - reported to the parent, which raises
                remote.send(("error", traceback.format_exc()))
    except Exception:  # noqa: BLE001 - the object could not be built
        remote.send(("error", traceback.format_exc()))
    except KeyboardInterrupt:  # Ctrl-C reaches the workers too; the parent handles it
        pass
    finally:
        remote.close()


__all__ = ["Worker", "context", "worker_loop"]
