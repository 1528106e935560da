"""gaitopt: energy-optimal gaits of legged robots by trajectory optimization of their hybrid
dynamics, from Python.

The entry points:

- ``Problem.load(path)`` / ``Problem.from_dict(data, base_dir)``: a validated gait problem;
- ``solve(problem, ipopt=..., time_limit=..., warm_start=...)``: a ``Solution`` with its summary
  and NumPy trajectories per domain, ``save(path)`` to write it;
- ``verify(solution)``: the independent physics checks, a ``VerifyReport``;
- ``run_study(study_file, out_dir, jobs)``: a whole study in child processes;
- ``GaitLibrary.load(path)``: a study's ``library.json``; ``reference(gait, speed, time)``
  (interpolated across speeds, with torques and contact forces) or ``evaluator(gait)`` for a
  controller.

Errors are ``GaitoptError`` subclasses (``ProblemError``, ``SolveError``, ``SolutionError``,
``VerifyError``, ``StudyError``, ``LibraryError``) with the command line's messages.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Dict, Mapping, Optional, Union

from . import _native
from ._native import (
    Domain,
    Evaluator,
    GaitLibrary,
    GaitoptError,
    LibraryDomain,
    LibraryError,
    LibraryPoint,
    Problem,
    ProblemError,
    Reference,
    Solution,
    SolutionError,
    SolveError,
    StudyError,
    VerifyError,
    VerifyReport,
    verify,
)
from ._study_worker import launcher

PathLike = Union[str, "os.PathLike[str]"]

__all__ = [
    "Domain",
    "Evaluator",
    "GaitLibrary",
    "GaitoptError",
    "LibraryDomain",
    "LibraryError",
    "LibraryPoint",
    "Problem",
    "ProblemError",
    "Reference",
    "Solution",
    "SolutionError",
    "SolveError",
    "StudyError",
    "VerifyError",
    "VerifyReport",
    "run_study",
    "solve",
    "verify",
]


def _as_problem(problem: Union[Problem, PathLike, Mapping[str, Any]]) -> Problem:
    """A ``Problem`` from a ``Problem``, a problem file's path or a dict of its schema."""
    if isinstance(problem, Problem):
        return problem
    if isinstance(problem, Mapping):
        return Problem.from_dict(dict(problem))
    if isinstance(problem, (str, os.PathLike)):
        return Problem.load(problem)
    raise TypeError(
        f"problem must be a gaitopt.Problem, a path or a dict, got {type(problem).__name__}"
    )


def solve(
    problem: Union[Problem, PathLike, Mapping[str, Any]],
    *,
    ipopt: Optional[Mapping[str, Union[str, int, float]]] = None,
    time_limit: Optional[float] = None,
    warm_start: Optional[Union[Solution, PathLike]] = None,
    warm_start_from: str = "kept",
) -> Solution:
    """Solves a problem (a ``Problem``, a problem file's path, or a dict of the problem file's
    schema whose relative paths resolve against the current folder; use
    ``Problem.from_dict(data, base_dir)`` for another folder) and returns its ``Solution``,
    also when Ipopt did not converge (see ``Solution.converged``).

    ``ipopt``: Ipopt options applied after the problem's own, e.g. ``{"print_level": 0}``.
    ``time_limit``: wall-clock seconds instead of the problem's ``time_limit``.
    ``warm_start``: an earlier ``Solution`` or solution file to start from;
    ``warm_start_from``: ``"kept"`` (the iterate its solve kept before the end) or
    ``"optimum"``. Ctrl-C stops the solve and raises ``KeyboardInterrupt``.
    """
    return _native.solve(
        _as_problem(problem),
        ipopt=dict(ipopt) if ipopt is not None else None,
        time_limit=time_limit,
        warm_start=warm_start,
        warm_start_from=warm_start_from,
    )


def run_study(
    study_file: PathLike,
    out_dir: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    *,
    restart: bool = False,
    progress: Optional[Callable[[Dict[str, Any], int, int], None]] = None,
) -> Dict[str, Any]:
    """Runs (or resumes) a study file, as ``gaitopt study`` does: every gait over its speed
    grid, several starts per speed, ``jobs`` child processes at a time (default: the number
    of cores), into ``out_dir`` (default ``study-<stem>``), which then holds the solutions,
    ``starts.csv``, ``library.csv`` and ``library.json``. ``restart`` discards a directory of
    another study instead of refusing it.

    ``progress(record, finished, total)`` is called after each start with its record (a row of
    ``starts.csv`` as a dict). Returns ``{"dir", "starts", "gaits"}``, ``gaits`` one dict per
    gait: ``gait``, ``feasible_range`` ((low, high) m/s or None), ``min_cost_of_transport``
    and ``speed_of_min``. Ctrl-C ends the process, as it ends ``gaitopt study`` (run the
    study again to resume it); an exception of ``progress`` stops further calls and is
    raised when the study has finished. Raises ``StudyError``.
    """
    with launcher() as worker:
        return _native.run_study(
            os.fspath(study_file),
            os.fspath(out_dir) if out_dir is not None else None,
            worker,
            jobs=jobs,
            restart=restart,
            progress=progress,
        )
