"""The console script leaves with ``os._exit`` after doing what the interpreter's shutdown does that keeps
anything (cli/main.py ``leave``): these tests hold it to that — the exit code, unflushed output, ``atexit``
callbacks, threads that are not daemons, and the stop-signal path."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def _console(body: str) -> subprocess.CompletedProcess:
    """Run ``console()`` in a fresh interpreter with ``main`` replaced by ``body`` (a function body)."""
    program = textwrap.dedent("""
        import atexit, sys, threading, time
        from shiftmass.cli import main as cli

        def fake_main():
        {body}
        cli.main = fake_main
        cli.console()
        print("not reached")
    """).format(body=textwrap.indent(textwrap.dedent(body), "    "))
    return subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=60)


def test_exit_code_and_buffered_output_survive():
    done = _console("""
        sys.stdout.write("partial line without newline")
        sys.stderr.write("to stderr")
        return 3
    """)
    assert done.returncode == 3
    assert done.stdout == "partial line without newline"
    assert done.stderr == "to stderr"


def test_atexit_callbacks_and_non_daemon_threads_finish_first():
    done = _console("""
        atexit.register(lambda: print("atexit ran", flush=False))

        def late():
            time.sleep(0.3)
            print("thread finished", flush=False)

        threading.Thread(target=late).start()  # not a daemon: the interpreter would wait for it
        return 0
    """)
    assert done.returncode == 0
    assert done.stdout.splitlines() == ["thread finished", "atexit ran"]  # threads first, as Py_Finalize


def test_a_stop_signal_code_leaves_without_waiting_for_threads():
    done = _console("""
        def never():
            time.sleep(60)

        threading.Thread(target=never).start()
        print("stopping")
        return 130
    """)
    assert done.returncode == 130
    assert done.stdout == "stopping\n"
