"""The worker of ``run_study``: a study starts each of its starts as a child process
``<worker> study-worker JOB``; ``launcher()`` writes such a worker, a script that runs
``main`` in a fresh interpreter (this one's) importing this very package."""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import sys
import tempfile
import threading
from typing import Iterator, List, Optional

import gaitopt

from . import _native


@contextlib.contextmanager
def launcher() -> Iterator[str]:
    """The path of a worker script, valid inside the ``with`` block. While it lasts, Ctrl-C
    (in the main thread) ends this process as it ends ``gaitopt study``: the workers see their
    parent go and stop, and a new run of the study resumes where it stopped."""
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(gaitopt.__file__)))
    with tempfile.TemporaryDirectory(prefix="gaitopt-worker-") as folder:
        path = os.path.join(folder, "gaitopt-study-worker")
        with open(path, "w", encoding="utf-8") as script:
            script.write(
                f"#!{sys.executable}\n"
                "import sys\n"
                f"sys.path.insert(0, {package_parent!r})\n"
                "from gaitopt._study_worker import main\n"
                "sys.exit(main(sys.argv[1:]))\n"
            )
        os.chmod(path, stat.S_IRWXU)
        in_main_thread = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_DFL) if in_main_thread else None
        try:
            yield path
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)


def main(arguments: Optional[List[str]] = None) -> int:
    """The worker's command line, ``study-worker JOB``; returns its exit status."""
    arguments = sys.argv[1:] if arguments is None else arguments
    if len(arguments) != 2 or arguments[0] != _native.WORKER_COMMAND:
        print(f"usage: {_native.WORKER_COMMAND} JOB (started by gaitopt.run_study)", file=sys.stderr)
        return 1
    return _native.study_worker(arguments[1])
