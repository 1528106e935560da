"""The shipped gait library (examples/library.json: PF and BG at 1.9, 2.0 and 2.1 m/s) evaluated
as a controller would: at the library's speeds, between them, and outside the feasible range."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gaitopt
from conftest import REPO

LIBRARY = REPO / "examples" / "library.json"
GAITS = ["PF", "BG"]


@pytest.fixture(scope="module")
def library() -> gaitopt.GaitLibrary:
    return gaitopt.GaitLibrary.load(LIBRARY)


def bernstein(coefficients: np.ndarray, s: float) -> np.ndarray:
    """A Bezier polynomial at phase ``s``, row by row (this test's own evaluation)."""
    n = coefficients.shape[-1] - 1
    basis = np.array([math.comb(n, r) * s**r * (1 - s) ** (n - r) for r in range(n + 1)])
    return coefficients @ basis


def at_phase(evaluator: gaitopt.Evaluator, speed: float, domain: int, phase: float) -> gaitopt.Reference:
    """The reference at ``phase`` of domain ``domain`` at ``speed`` (found from its durations)."""
    start = 0.0
    for _ in range(domain):
        start += evaluator.reference(speed, start).domain_duration
    duration = evaluator.reference(speed, start).domain_duration
    reference = evaluator.reference(speed, start + phase * duration)
    assert reference.domain_index == domain and reference.phase == pytest.approx(phase, abs=1e-9)
    return reference


@pytest.mark.parametrize("gait", GAITS)
def test_references_at_library_speeds_follow_its_polynomials(library, gait):
    evaluator = library.evaluator(gait)
    np.testing.assert_allclose(evaluator.speeds, library.speeds(gait))
    assert evaluator.speed_range == library.feasible_range(gait)
    assert evaluator.joints == library.joints(gait)
    for speed in evaluator.speeds:
        point = library.nearest(gait, speed)
        assert evaluator.reference(speed, 0.0).stride_time == pytest.approx(point.stride_time, rel=1e-12)
        start = 0.0
        for d, domain in enumerate(point.domains):
            for s in (0.0, 0.37, 0.9):
                reference = evaluator.reference(speed, start + s * domain.duration)
                assert reference.domain == domain.name and reference.domain_index == d
                assert reference.phase == pytest.approx(s, abs=1e-9)
                np.testing.assert_allclose(reference.q, bernstein(domain.bezier, reference.phase), atol=1e-9)
            # At the library's own samples the torques and forces are the library's.
            for k, s in enumerate(domain.phases):
                if s >= 1.0:
                    continue
                reference = evaluator.reference(speed, start + s * domain.duration)
                np.testing.assert_allclose(reference.tau, domain.torques[k], atol=1e-6)
                stance = [evaluator.groups.index(g) for g in domain.stance]
                np.testing.assert_allclose(reference.forces[stance], domain.forces[k], atol=1e-6)
            start += domain.duration


@pytest.mark.parametrize("gait", GAITS)
def test_references_between_library_speeds_interpolate(library, gait):
    evaluator = library.evaluator(gait)
    low, high = evaluator.speeds[0], evaluator.speeds[1]
    middle = 0.5 * (low + high)
    for domain in range(len(library.nearest(gait, low).domains)):
        here, below, above = (at_phase(evaluator, v, domain, 0.4) for v in (middle, low, high))
        # Linear in speed at a fixed phase of a domain.
        np.testing.assert_allclose(here.q, 0.5 * (below.q + above.q), atol=1e-9)
        np.testing.assert_allclose(here.tau, 0.5 * (below.tau + above.tau), atol=1e-6)
        assert min(below.stride_time, above.stride_time) <= here.stride_time <= max(below.stride_time, above.stride_time)
    # Continuous across a library speed.
    t = 0.3 * evaluator.reference(high, 0.0).stride_time
    at = evaluator.reference(high, t)
    for v in (high - 1e-7, high + 1e-7):
        near = evaluator.reference(v, t)
        assert near.domain_index == at.domain_index
        np.testing.assert_allclose(near.q, at.q, atol=1e-4)


@pytest.mark.parametrize("gait", GAITS)
def test_reference_shapes_stance_and_forces(library, gait):
    evaluator = library.evaluator(gait)
    joints, groups = len(evaluator.joints), len(evaluator.groups)
    assert joints == 12 and evaluator.groups == ["front", "rear"]
    reference = library.reference(gait, 1.95, 0.05)
    assert reference.q.shape == reference.qd.shape == reference.qdd.shape == reference.tau.shape == (joints,)
    assert reference.forces.shape == (groups, 2) and len(reference.in_stance) == groups
    assert reference.speed == 1.95
    point = library.nearest(gait, 1.95)
    start = 0.0
    for domain in point.domains:
        middle = evaluator.reference(1.95, start + 0.5 * domain.duration)
        assert middle.domain == domain.name
        assert [g for g, standing in zip(evaluator.groups, middle.in_stance) if standing] == domain.stance
        swing = [g for g, standing in enumerate(middle.in_stance) if not standing]
        np.testing.assert_array_equal(middle.forces[swing], 0.0)
        if domain.stance:
            assert middle.forces[:, 1].sum() > 0
        start += domain.duration


def test_derivatives_and_periodicity(library):
    evaluator = library.evaluator("PF")
    t, h = 0.3 * library.nearest("PF", 1.95).domains[0].duration, 1e-6
    here = evaluator.reference(1.95, t)
    before, after = evaluator.reference(1.95, t - h), evaluator.reference(1.95, t + h)
    np.testing.assert_allclose(here.qd, (after.q - before.q) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(here.qdd, (after.qd - before.qd) / (2 * h), atol=1e-3)
    later = evaluator.reference(1.95, t + 3 * here.stride_time)
    np.testing.assert_allclose(later.q, here.q, atol=1e-9)
    assert later.domain == here.domain and later.time_in_stride == pytest.approx(here.time_in_stride, abs=1e-12)


def test_lookups_that_fail(library):
    with pytest.raises(gaitopt.LibraryError, match="no gait `TR` on variant `nominal` \\(it has BG/nominal, PF/nominal\\)"):
        library.reference("TR", 2.0, 0.0)
    with pytest.raises(gaitopt.LibraryError, match="no gait `PF` on variant `heavy`"):
        library.evaluator("PF", "heavy")
    for speed in (1.85, 2.2, float("nan")):
        with pytest.raises(gaitopt.LibraryError, match="outside the feasible range 1.900 to 2.100 m/s"):
            library.reference("PF", speed, 0.0)
    with pytest.raises(gaitopt.LibraryError, match="not a finite number"):
        library.evaluator("PF").reference(2.0, float("inf"))
    with pytest.raises(gaitopt.LibraryError, match="nowhere.json"):
        gaitopt.GaitLibrary.load(REPO / "nowhere.json")
