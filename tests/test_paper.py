"""The paper's own numbers: Table 4 and the minimum common lengths of cases A, B, C."""

import math

import pytest

from planners import feasible_lengths
from planners.intervals import earliest_common
from planners.paper import CASES, MIN_COMMON, SLOTS, TABLE4

INF = math.inf


def _sets(case):
    return [feasible_lengths(start, (*slot, 0.0), 1.0) for start, slot in zip(CASES[case], SLOTS)]


@pytest.mark.parametrize("case", "ABC")
def test_table4(case):
    for i, (fs, (lm, l1, l2)) in enumerate(zip(_sets(case), TABLE4[case]), start=1):
        assert fs.lm == pytest.approx(lm, abs=5e-5), f"case {case} UAV {i} lm"
        for got, want, name in ((fs.l1, l1, "l1"), (fs.l2, l2, "l2")):
            if want == INF:
                assert got == INF, f"case {case} UAV {i} {name}"
            else:
                assert got == pytest.approx(want, abs=5e-5), f"case {case} UAV {i} {name}"
        assert (fs.region == "nablaO") == (l1 < INF)


@pytest.mark.parametrize("case", "ABC")
def test_minimum_common_length(case):
    sets = _sets(case)
    t = earliest_common([fs.intervals for fs in sets])
    assert t == pytest.approx(MIN_COMMON[case], abs=5e-5)
    assert all(t in fs for fs in sets)


def test_case_b_uav2_flies_l2_and_case_c_uav4_elongates_from_its_ccc():
    # The paper's narrative: B's UAV 2 is pushed across its gap to l2; in C, 8.0845 > l2 of UAV 4.
    b2 = _sets("B")[1]
    assert earliest_common([fs.intervals for fs in _sets("B")]) == pytest.approx(b2.l2, abs=1e-12)
    c4 = _sets("C")[3]
    assert c4.l1 < c4.l2 < MIN_COMMON["C"]
