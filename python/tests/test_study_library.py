"""A small study run from Python (pronking on a coarse grid over 1.9-2.1 m/s, two workers)
and the gait library it writes, whose references reproduce its solutions (test_library.py
evaluates the shipped library between and outside its speeds)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import gaitopt
from conftest import REPO, pf_dict

SPEEDS = [1.9, 2.0, 2.1]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The study's folder, its result and the records `progress` saw."""
    folder = tmp_path_factory.mktemp("study")
    problem = pf_dict()
    problem["model"] = str(REPO / "models" / "a1.urdf")
    problem["gait"]["domains"][0]["intervals"] = 7
    problem["gait"]["domains"][1]["intervals"] = 4
    (folder / "pf_small.json").write_text(json.dumps(problem))
    spec = {
        "description": "small study from Python",
        "gaits": {"PF": "pf_small.json"},
        "speeds": {"from": SPEEDS[0], "to": SPEEDS[-1], "step": 0.1},
        "seed_speed": 2.0,
        "cold_starts": 1,
        "option_sets": {"shipped": {}},
        "budget": {
            "warm": {"max_iterations": 150},
            "cold": {"max_iterations": 300},
            "hang_guard_seconds": 600,
        },
    }
    (folder / "study.json").write_text(json.dumps(spec))
    seen = []
    result = gaitopt.run_study(
        folder / "study.json",
        folder / "out",
        jobs=2,
        progress=lambda record, finished, total: seen.append((record, finished, total)),
    )
    return folder / "out", result, seen


def test_study_runs_and_reports(study):
    out, result, seen = study
    assert Path(result["dir"]) == out
    assert result["starts"] == len(seen) > 0
    assert [finished for _, finished, _ in seen] == list(range(1, len(seen) + 1))
    assert all(record["gait"] == "PF" for record, _, _ in seen)
    (gait,) = result["gaits"]
    assert gait["gait"] == "PF"
    assert gait["feasible_range"] == (SPEEDS[0], SPEEDS[-1])
    assert gait["min_cost_of_transport"] > 0 and gait["speed_of_min"] in SPEEDS
    for name in ("starts.csv", "library.csv", "library.json"):
        assert (out / name).is_file(), name


def test_a_finished_study_resumes_without_solving(study):
    out, result, _ = study
    seen = []
    again = gaitopt.run_study(out.parent / "study.json", out, jobs=1, progress=lambda *a: seen.append(a))
    assert seen == [] and again["starts"] == result["starts"]
    assert again["gaits"] == result["gaits"]


def test_bad_study_file_raises_study_error(tmp_path):
    (tmp_path / "study.json").write_text('{"gaits": {}}')
    with pytest.raises(gaitopt.StudyError, match="study.json"):
        gaitopt.run_study(tmp_path / "study.json", tmp_path / "out")


def bernstein(coefficients: np.ndarray, s: float) -> np.ndarray:
    """A Bezier polynomial of order 5 at phase ``s``, row by row (this test's own evaluation)."""
    n = coefficients.shape[-1] - 1
    basis = np.array([math.comb(n, r) * s**r * (1 - s) ** (n - r) for r in range(n + 1)])
    return coefficients @ basis


def test_library_references_reproduce_the_solutions(study):
    out, _, _ = study
    library = gaitopt.GaitLibrary.load(out / "library.json")
    assert library.gaits == [("PF", "nominal")]
    np.testing.assert_allclose(library.speeds("PF"), SPEEDS)
    assert library.feasible_range("PF") == (SPEEDS[0], SPEEDS[-1])
    joints = library.joints("PF")
    assert len(joints) == 12
    for speed in SPEEDS:
        point = library.nearest("PF", speed + 0.01)
        assert point.speed == speed
        solution = gaitopt.Solution.load(out / point.solution)
        assert math.isclose(point.stride_time, solution.stride_time, rel_tol=1e-12)
        # Each thigh and calf of the library follows the reduced joint of its leg's contact
        # group; the hips are held at 0.
        groups = {"FR": "front", "FL": "front", "RR": "rear", "RL": "rear"}
        hips = [k for k, j in enumerate(joints) if "_hip_" in j]
        legs = [k for k in range(len(joints)) if k not in hips]
        reduced = [solution.joints.index(f"{groups[joints[k][:2]]}_{joints[k].split('_')[1]}") for k in legs]
        coordinates = [solution.coordinates.index(solution.joints[r]) for r in reduced]
        for d, (domain, library_domain) in enumerate(zip(solution.domains, point.domains)):
            assert library_domain.name == domain.name
            assert library_domain.bezier.shape == (12, 6)
            for t, s, q in zip(domain.time, domain.phase, domain.q):
                # A point on a domain's end belongs to the next domain.
                if s == 1.0:
                    continue
                reference = library.reference("PF", speed, t)
                assert reference.domain == domain.name and reference.domain_index == d
                assert abs(reference.phase - s) < 1e-9
                np.testing.assert_allclose(reference.q[legs], bernstein(domain.bezier[reduced], s), atol=1e-9)
                np.testing.assert_array_equal(reference.q[hips], 0.0)
                # The solved coordinates follow the polynomials as closely as the solution says.
                tracking = np.array(solution.summary["bezier_tracking"][d])[reduced]
                assert np.all(np.abs(reference.q[legs] - q[coordinates]) <= tracking + 1e-9)
