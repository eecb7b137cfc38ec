"""Run the simulations of ``nhmm run`` in a child process, so that the plots drawn after
them do not add to their memory.

What a recorded run loads stays loaded until its process ends: numba and LLVM (about
150 MiB), Rerun with pyarrow (about 70 MiB), MuJoCo; Python cannot unload a library.
Matplotlib (about 40 MiB) came on top of all of them at the run's end. :func:`in_child`
forks a child (``os.fork``) that runs the simulations and hands their results back
(pickled through a pipe); the child ends, the operating system takes its memory back,
and the parent, which never imported numba, Rerun or MuJoCo, draws. The parent's own
pages are shared with the child (copy on write) while the child runs, so the memory in
use at once is the child's peak, not the sum of two processes (docs/performance.md,
"Memory of a recorded run (session 12)"). A process's peak resident set as its parent
sees it (``os.wait4``, ``ru_maxrss``) includes the children it waited for: the child's
memory is counted, not hidden.

The child writes to the same file descriptors as the parent (progress, warnings).
:func:`available` says where this is done: on Linux, with the process's own standard
streams (a test's captured ``sys.stdout`` would not see the child's output). Anywhere
else the same work runs in the calling process.
"""

from __future__ import annotations

import gc
import os
import pickle
import select
import signal
import sys
import threading
import traceback
from collections.abc import Callable
from typing import BinaryIO, TypeVar

T = TypeVar("T")

FAILED = 70
"""The child's exit status when it could not hand back a result (``EX_SOFTWARE``)."""


def available() -> bool:
    """Whether :func:`in_child` forks (Linux, main thread, standard streams: module doc)."""
    return (
        sys.platform == "linux"
        and hasattr(os, "fork")
        and threading.current_thread() is threading.main_thread()
        and sys.stdout is sys.__stdout__
        and sys.stderr is sys.__stderr__
    )


def _send(fn: Callable[[], T], pipe: BinaryIO) -> None:
    """Pickle ``fn``'s result into ``pipe`` as it is written (no copy of it in memory), or
    what it raised, with the child's traceback as a note.
    """
    try:
        result = fn()
    except BaseException as err:  # everything goes back to the parent
        err.add_note("in nhmm's run process:\n" + "".join(traceback.format_exc()))
        try:
            pickle.loads(pickle.dumps(err))  # an exception whose arguments do not round-trip
        except Exception:  # one that does not pickle: its text does
            text = f"{type(err).__name__}: {err}\n" + "".join(traceback.format_exc())
            err = RuntimeError(text)
        pickle.dump(("raised", err), pipe)
        return
    pickle.dump(("ok", result), pipe)


def _child(fn: Callable[[], T], fd: int, parent: int) -> None:
    """The forked child: run ``fn``, send its result through ``fd``, end (never returns)."""
    status = 0
    try:
        _die_with(parent)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        with os.fdopen(fd, "wb") as pipe:
            _send(fn, pipe)
        rerun = sys.modules.get("rerun")
        if rerun is not None:  # what the normal end (atexit) would flush
            rerun.rerun_shutdown()
    except BaseException:  # a result that does not pickle: the parent reports it missing
        traceback.print_exc()
        status = FAILED
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(status)


def _die_with(parent: int) -> None:
    """End this child (SIGKILL) when its parent ends: a parent killed (``kill -9``, the
    OOM killer) does not leave an orphan run going (Linux ``PR_SET_PDEATHSIG``).
    """
    import ctypes

    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
    if os.getppid() != parent:  # it ended before prctl took effect
        os._exit(FAILED)


SI_KERNEL = 0x80
"""``si_code`` of a signal the kernel sent, a terminal's Ctrl-C among them (to its whole
foreground process group: the child has its own); one sent by ``kill`` is forwarded."""


def in_child(fn: Callable[[], T]) -> T:
    """``fn()``, computed in a forked child when :func:`available` (else here): its result
    (it must pickle), or what it raised, raised here.

    Ctrl-C at a terminal reaches both processes: the child handles it as the calling
    process would have (a run stops early and says so), the parent waits for it. A SIGINT
    sent to the parent alone (``kill -INT``) is passed on to the child.

    Raises:
        RuntimeError: The child ended without a result (killed, or out of memory).
    """
    if not available():
        return fn()
    sigint = {signal.SIGINT}
    forward = signal.getsignal(signal.SIGINT) is not signal.SIG_IGN
    parent = os.getpid()
    read, write = os.pipe()
    for stream in (sys.stdout, sys.stderr):  # printed so far: once, by the parent
        stream.flush()
    signal.pthread_sigmask(signal.SIG_BLOCK, sigint)
    gc.freeze()  # the child's collections leave the parent's objects (and pages) alone
    try:
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child ends in _child
            os.close(read)
            _child(fn, write, parent)
        os.close(write)
        with os.fdopen(read, "rb") as pipe:
            while not select.select([pipe], [], [], 0.1)[0]:  # the child runs
                info = signal.sigtimedwait(sigint, 0)
                if info is not None and forward and info.si_code != SI_KERNEL:
                    os.kill(pid, signal.SIGINT)
            try:
                kind, value = pickle.load(pipe)
            except Exception as err:  # EOF: it ended without a result
                kind, value = "", err
        _, status = os.waitpid(pid, 0)
    finally:
        gc.unfreeze()
        while signal.sigtimedwait(sigint, 0) is not None:  # the child's Ctrl-C, handled
            pass
        signal.pthread_sigmask(signal.SIG_UNBLOCK, sigint)
    if kind == "ok":
        return value
    if kind == "raised":
        raise value
    code = os.waitstatus_to_exitcode(status)
    raise RuntimeError(
        f"nhmm's run process ended ({code}) without handing back its result"
    ) from value
