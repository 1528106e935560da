"""Solving from a file and from a dict, warm starts, stops, the arrays of a solution and the
errors of bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gaitopt
from conftest import PF_FILE, PROBLEMS, QUIET, pf_dict


def test_cold_solve_from_file_converges(pf_cold):
    assert pf_cold.converged, pf_cold.status
    assert pf_cold.stopped is None
    assert pf_cold.gait == "PF"
    assert pf_cold.speed == 2.0
    assert pf_cold.cost_of_transport > 0
    assert pf_cold.iterations > 0
    assert pf_cold.max_violation < 1e-6
    durations = pf_cold.domain_durations
    assert durations.shape == (2,)
    assert math.isclose(durations.sum(), pf_cold.stride_time, rel_tol=1e-12)
    assert pf_cold.duty_factor.shape == (len(pf_cold.groups),)
    assert math.isclose(pf_cold.summary["cost_of_transport"], pf_cold.cost_of_transport)


def test_seconds_split_the_solve_and_the_kkt_solver_counts_its_work(pf_cold):
    seconds = pf_cold.seconds
    # pf_2ms.json uses gaitopt's KKT solver: its factorisations and solves are part of Ipopt's time.
    assert 0 < seconds["kkt_factorizations"] + seconds["kkt_solves"] < seconds["ipopt"]
    kkt = pf_cold.summary["kkt"]
    assert kkt["factorizations"] - kkt["wrong_inertia"] > pf_cold.iterations
    assert kkt["factor_seconds"] == seconds["kkt_factorizations"]


def test_arrays_have_the_shapes_of_the_problem(pf_cold):
    n, m = len(pf_cold.coordinates), len(pf_cold.joints)
    problem = pf_dict()
    domains = pf_cold.domains
    assert [d.name for d in domains] == [d["name"] for d in problem["gait"]["domains"]]
    for domain, spec in zip(domains, problem["gait"]["domains"]):
        points = 2 * spec["intervals"] + 1
        assert domain.time.shape == (points,)
        assert domain.phase[0] == 0.0 and math.isclose(domain.phase[-1], 1.0)
        assert np.all(np.diff(domain.time) > 0)
        assert math.isclose(domain.time[-1] - domain.time[0], domain.duration, rel_tol=1e-9)
        for array in (domain.q, domain.v, domain.a):
            assert array.shape == (points, n)
        assert domain.tau.shape == (points, m)
        assert domain.forces.shape[:2] == (points, len(spec["stance"]))
        assert domain.bezier.shape == (m, 6)
        assert np.all(np.isfinite(domain.q))
    stance = domains[0]
    # In stance the ground carries the robot: the mean vertical force is positive.
    assert stance.forces[..., -1].sum(axis=1).mean() > 0


def test_solve_from_dict_matches_the_file(monkeypatch, pf_cold):
    # Relative paths of a dict resolve against the current folder by default.
    monkeypatch.chdir(PROBLEMS)
    from_dict = gaitopt.solve(pf_dict(), ipopt=QUIET)
    assert from_dict.converged, from_dict.status
    assert from_dict.cost_of_transport > 0
    assert math.isclose(from_dict.cost_of_transport, pf_cold.cost_of_transport, rel_tol=1e-6)


def test_dict_paths_resolve_against_base_dir():
    problem = gaitopt.Problem.from_dict(pf_dict(), base_dir=PROBLEMS)
    assert problem.gait == "PF" and problem.speed == 2.0
    assert problem.domains == ["A", "T"]
    model = problem.to_dict()["model"]
    assert model.endswith("a1.urdf") and (PROBLEMS / "../models/a1.urdf").resolve().samefile(model)


def test_problem_edits_validate_again():
    problem = gaitopt.Problem.load(PF_FILE)
    faster = problem.with_speed(2.05)
    assert faster.speed == 2.05 and problem.speed == 2.0
    assert faster.to_dict() == {**problem.to_dict(), "speed": 2.05}
    finer = problem.refined(2)
    intervals = [d["intervals"] for d in problem.to_dict()["gait"]["domains"]]
    assert [d["intervals"] for d in finer.to_dict()["gait"]["domains"]] == [2 * n for n in intervals]
    with pytest.raises(gaitopt.ProblemError, match="speed"):
        problem.with_speed(-1.0)
    with pytest.raises(gaitopt.ProblemError, match="intervals"):
        problem.refined(1000)


def test_warm_start_takes_fewer_iterations(tmp_path, pf_cold):
    neighbour = gaitopt.Problem.load(PF_FILE).with_speed(2.05)
    cold = gaitopt.solve(neighbour, ipopt=QUIET)
    warm = gaitopt.solve(neighbour, ipopt=QUIET, warm_start=pf_cold)
    assert cold.converged and warm.converged
    assert warm.iterations < cold.iterations, (warm.iterations, cold.iterations)
    assert math.isclose(warm.cost_of_transport, cold.cost_of_transport, rel_tol=1e-3)
    # The same start from the solution's file.
    saved = tmp_path / "pf.solution.json"
    pf_cold.save(saved)
    from_file = gaitopt.solve(neighbour, ipopt=QUIET, warm_start=saved)
    assert from_file.iterations == warm.iterations
    from_optimum = gaitopt.solve(neighbour, ipopt=QUIET, warm_start=str(saved), warm_start_from="optimum")
    assert from_optimum.converged


def test_verify_passes(tmp_path, pf_cold):
    report = gaitopt.verify(pf_cold)
    assert report.passed, str(report)
    assert report.failures == []
    names = [c["name"] for c in report.checks]
    assert len(names) > 5 and all(c["passed"] for c in report.checks)
    assert str(report).startswith("verify: PF at 2 m/s")
    assert report.to_dict()["passed"] is True
    # A solution read back from its file finds its problem file as `gaitopt verify` does.
    saved = tmp_path / "pf.solution.json"
    pf_cold.save(saved)
    loaded = gaitopt.Solution.load(saved)
    assert loaded.cost_of_transport == pf_cold.cost_of_transport
    assert gaitopt.verify(loaded).passed


def test_time_limit_stops_the_solve():
    stopped = gaitopt.solve(PF_FILE, ipopt=QUIET, time_limit=1e-6)
    assert not stopped.converged
    assert stopped.stopped == "time_limit"
    assert "time limit" in stopped.status


def test_bad_dict_names_the_field():
    data = pf_dict()
    data["gait"]["domains"][1]["intervals"] = 0
    with pytest.raises(gaitopt.ProblemError) as error:
        gaitopt.Problem.from_dict(data, base_dir=PROBLEMS)
    message = str(error.value)
    # The command line's message: `<file>: field `<field>`: <reason>`.
    assert f"{PROBLEMS / '<problem dict>'}: field `gait.domains[1].intervals`: must be at least 1" in message
    assert isinstance(error.value, gaitopt.GaitoptError)

    data = pf_dict()
    data["sped"] = 2.0
    with pytest.raises(gaitopt.ProblemError, match="unknown field `sped`"):
        gaitopt.solve(data)


def test_missing_files_raise_typed_errors(tmp_path):
    missing = tmp_path / "missing.json"
    with pytest.raises(gaitopt.ProblemError, match="cannot read the problem file"):
        gaitopt.solve(missing)
    with pytest.raises(gaitopt.SolutionError, match="cannot read"):
        gaitopt.Solution.load(missing)
    with pytest.raises(gaitopt.LibraryError, match="cannot read"):
        gaitopt.GaitLibrary.load(missing)
    with pytest.raises(gaitopt.SolutionError, match=str(missing)):
        gaitopt.solve(PF_FILE, warm_start=missing)


def test_bad_options_raise():
    with pytest.raises(gaitopt.SolveError, match="Ipopt option `tol` must be a string or a number"):
        gaitopt.solve(PF_FILE, ipopt={"tol": True, **QUIET})
    with pytest.raises(TypeError, match="warm_start"):
        gaitopt.solve(PF_FILE, warm_start=3)
    with pytest.raises(ValueError, match="warm_start_from"):
        gaitopt.solve(PF_FILE, warm_start=PF_FILE, warm_start_from="best")
    with pytest.raises(TypeError, match="problem must be"):
        gaitopt.solve(42)


def test_verify_against_another_problem_raises(tmp_path, pf_cold):
    saved = tmp_path / "pf.solution.json"
    pf_cold.save(saved)
    bounding = gaitopt.Problem.load(PROBLEMS / "bg_2ms.json")
    with pytest.raises(gaitopt.VerifyError, match=f"cannot verify {saved}: solution field `domains`"):
        gaitopt.verify(gaitopt.Solution.load(saved), bounding)


def test_unwritable_solution_raises(tmp_path, pf_cold):
    with pytest.raises(gaitopt.SolutionError, match="cannot write the solution to"):
        pf_cold.save(tmp_path / "no such folder" / "pf.solution.json")


def test_problem_dict_round_trips():
    problem = gaitopt.Problem.load(PF_FILE)
    again = gaitopt.Problem.from_dict(problem.to_dict())
    assert again.to_dict() == problem.to_dict()


def test_warm_start_of_another_gait_raises(pf_cold):
    with pytest.raises(gaitopt.SolutionError, match="warm-start solution of .*pf_2ms.json\\): cannot warm-start from it"):
        gaitopt.solve(PROBLEMS / "bg_2ms.json", ipopt=QUIET, warm_start=pf_cold)
