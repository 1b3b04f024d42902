"""Shared fixtures. ../shared (real NAIF kernels) is optional: tests that need it skip without it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("SLINAV_SHARED", ROOT.parent / "shared"))
KERNELS = SHARED / "kernels"
PROBLEM_A = ROOT / "problems" / "orex_orbit_a.yaml"
PROBLEM_B = ROOT / "problems" / "orex_orbit_b.yaml"


def shared_kernel(name: str) -> Path:
    path = KERNELS / name
    if not path.is_file():
        pytest.skip(f"{path} not available (../shared absent)")
    return path


@pytest.fixture(scope="session")
def problem_a():
    from slinav_opt.config import load_problem

    return load_problem(PROBLEM_A)


@pytest.fixture(scope="session")
def problem_b():
    from slinav_opt.config import load_problem

    return load_problem(PROBLEM_B)


def _arc_ephemeris(problem):
    from slinav_opt import ephemeris

    et0 = ephemeris.et_from_utc(problem.arc.start_utc)
    et1 = ephemeris.et_from_utc(problem.arc.end_utc)
    return ephemeris.build_arc_ephemeris(problem, et0, et1)


@pytest.fixture(scope="session")
def eph_a(problem_a):
    return _arc_ephemeris(problem_a)


@pytest.fixture(scope="session")
def eph_b(problem_b):
    return _arc_ephemeris(problem_b)
