"""The numerical examples of Chen, Wang and Lu, *Elongation of Curvature-Bounded Path*.

Six UAVs (turning radius 1) fly to a triangle formation; all final headings are +x.
Tables 1-3 give three random start configurations (cases A, B, C); Table 4 the lengths
``lm``, ``l1``, ``l2`` of every UAV; the text the minimum common lengths.
"""

import math
from typing import Tuple

SQ3 = math.sqrt(3.0)

#: Final positions of UAV 1..6 (the triangle formation); final heading 0 for all.
SLOTS = ((SQ3, 0.0), (0.0, 1.0), (-SQ3, 2.0), (-SQ3, 0.0), (-SQ3, -2.0), (0.0, -1.0))

#: Tables 1-3: start pose (x, y, theta) of UAV 1..6 per case.
CASES = {
    "A": (
        (3.5313, -0.8619, 0.5305),
        (1.2238, 0.9698, 4.8689),
        (-3.5775, 1.3472, 1.6328),
        (1.6878, 0.9028, 2.5119),
        (2.9336, 0.0854, 5.4582),
        (1.1577, -0.0281, 5.1353),
    ),
    "B": (
        (4.3627, -1.0457, 6.0141),
        (-2.3376, 0.2700, 0.2919),
        (2.1806, 3.3248, 5.0283),
        (-0.8038, 3.4410, 0.8915),
        (-4.5537, -1.3816, 2.6500),
        (1.5350, -0.2869, 5.7537),
    ),
    "C": (
        (1.8829, 4.4956, 0.7477),
        (-0.9264, 0.0596, 3.1313),
        (-3.1202, 1.1104, 6.0302),
        (-4.4641, 1.4021, 0.5136),
        (1.6253, -3.9714, 3.9600),
        (-0.7889, -2.7028, 1.4063),
    ),
}

_INF = math.inf
#: Table 4 as printed: (lm, l1, l2) of UAV 1..6 per case, four decimals.
TABLE4 = {
    "A": (
        (7.3871, _INF, _INF),
        (5.7164, _INF, _INF),
        (7.0162, _INF, _INF),
        (6.7435, _INF, _INF),
        (9.7219, _INF, _INF),
        (6.7160, _INF, _INF),
    ),
    "B": (
        (8.5854, _INF, _INF),
        (2.4540, 2.7219, 8.7279),
        (8.6103, _INF, _INF),
        (8.4646, _INF, _INF),
        (6.3674, _INF, _INF),
        (7.0891, _INF, _INF),
    ),
    "C": (
        (8.0845, _INF, _INF),
        (5.9104, _INF, _INF),
        (7.8796, _INF, _INF),
        (3.3402, 3.6783, 7.8609),
        (6.6030, _INF, _INF),
        (7.6161, _INF, _INF),
    ),
}

#: The minimum common lengths (= times at unit speed) the paper reports.
MIN_COMMON = {"A": 9.7219, "B": 8.7279, "C": 8.0845}

#: Turning radius of every UAV in the examples.
RADIUS = 1.0


def goals(heading: float = 0.0) -> Tuple[Tuple[float, float, float], ...]:
    """The formation slots as goal poses."""
    return tuple((x, y, heading) for x, y in SLOTS)
