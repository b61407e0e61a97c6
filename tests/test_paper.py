"""The paper's own numbers: Table 4 and the minimum common lengths of cases A, B, C."""
import math

import pytest

from planners import feasible_lengths
from planners.intervals import earliest_common

SQ3 = math.sqrt(3.0)
SLOTS = [(SQ3, 0.0), (0.0, 1.0), (-SQ3, 2.0), (-SQ3, 0.0), (-SQ3, -2.0), (0.0, -1.0)]
CASES = {  # Tables 1-3: initial position and heading of UAV 1..6
    "A": [((3.5313, -0.8619), 0.5305), ((1.2238, 0.9698), 4.8689), ((-3.5775, 1.3472), 1.6328),
          ((1.6878, 0.9028), 2.5119), ((2.9336, 0.0854), 5.4582), ((1.1577, -0.0281), 5.1353)],
    "B": [((4.3627, -1.0457), 6.0141), ((-2.3376, 0.2700), 0.2919), ((2.1806, 3.3248), 5.0283),
          ((-0.8038, 3.4410), 0.8915), ((-4.5537, -1.3816), 2.6500), ((1.5350, -0.2869), 5.7537)],
    "C": [((1.8829, 4.4956), 0.7477), ((-0.9264, 0.0596), 3.1313), ((-3.1202, 1.1104), 6.0302),
          ((-4.4641, 1.4021), 0.5136), ((1.6253, -3.9714), 3.9600), ((-0.7889, -2.7028), 1.4063)],
}
INF = math.inf
# Table 4: (lm, l1, l2) per UAV and case
TABLE4 = {
    "A": [(7.3871, INF, INF), (5.7164, INF, INF), (7.0162, INF, INF),
          (6.7435, INF, INF), (9.7219, INF, INF), (6.7160, INF, INF)],
    "B": [(8.5854, INF, INF), (2.4540, 2.7219, 8.7279), (8.6103, INF, INF),
          (8.4646, INF, INF), (6.3674, INF, INF), (7.0891, INF, INF)],
    "C": [(8.0845, INF, INF), (5.9104, INF, INF), (7.8796, INF, INF),
          (3.3402, 3.6783, 7.8609), (6.6030, INF, INF), (7.6161, INF, INF)],
}
MIN_COMMON = {"A": 9.7219, "B": 8.7279, "C": 8.0845}


def _sets(case):
    return [feasible_lengths((x, y, th), (*slot, 0.0), 1.0) for ((x, y), th), slot in zip(CASES[case], SLOTS)]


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
