"""Contacts: counted once, obstacles, the conservative skipping, the broad and narrow phases."""

import math

import numpy as np
import pytest

from dubins_env import formation_v0


def test_collisions_are_counted_once_per_contact_and_can_terminate():
    starts = np.array([[0.0, 0.0, 0.0], [3.05, 0.0, math.pi]])  # head on
    slots = np.array([[10.0, 0.0, 0.0], [10.0, 5.0, 0.0]])
    for mode, steps_expected in (("count", None), ("terminate", 26)):
        env = formation_v0.parallel_env(
            n_agents=2, formation=slots, collision_radius=0.25, on_collision=mode, arrival_time=20.0
        )
        env.reset(seed=0, options={"starts": starts})
        steps = 0
        while env.agents:
            _, _, terms, _, infos = env.step({a: np.zeros(1) for a in env.agents})
            steps += 1
        assert infos["vehicle_0"]["collisions"] == 1
        if steps_expected:
            # discs of 0.25 overlap once 3.05 - 2 t < 0.5: t > 1.275, the end of step 26 (dt = 0.05)
            assert steps == 26 and all(terms.values())


def test_obstacles_are_collisions_too():
    box = [[2.0, -1.0], [3.0, -1.0], [3.0, 1.0], [2.0, 1.0]]
    env = formation_v0.parallel_env(
        n_agents=1, formation=np.array([[10.0, 0.0, 0.0]]), obstacles=[box], arrival_time=5.0
    )
    env.reset(seed=0, options={"starts": np.array([[0.0, 0.0, 0.0]])})
    while env.agents:
        _, _, _, _, infos = env.step({a: np.zeros(1) for a in env.agents})
    assert infos["vehicle_0"]["collisions"] == 1


class PymunkReference:
    """Asks pymunk about every pair and every obstacle: the contacts as pymunk sees them."""

    def __init__(self, n, radius, obstacles):
        import pymunk

        self.space = pymunk.Space()
        self.bodies, self.shapes = [], []
        for k in range(n):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            body.position = (10.0 * k, 1e9)
            shape = pymunk.Circle(body, radius)
            self.space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
        self.ids = {shape: k for k, shape in enumerate(self.shapes)}
        for k, poly in enumerate(obstacles):
            shape = pymunk.Poly(self.space.static_body, [tuple(v) for v in poly])
            self.space.add(shape)
            self.ids[shape] = -1 - k
        self.touching = set()

    def contacts(self, positions):
        for body, (x, y) in zip(self.bodies, positions):
            body.position = (float(x), float(y))
            self.space.reindex_shapes_for_body(body)
        found = set()
        for i, shape in enumerate(self.shapes):
            for hit in self.space.shape_query(shape):
                j = self.ids[hit.shape]
                if j < 0 or j > i:
                    found.add((i, j))
        return found

    def update(self, positions):
        now = self.contacts(positions)
        began, self.touching = len(now - self.touching), now
        return began


def test_disc_contacts_are_decided_as_pymunk_decides_them_to_the_last_bit():
    # pairs at two radii and a few ulps either side, in every direction and at large
    # coordinates: numpy's test is pymunk's circle test on the same doubles
    from dubins_env.sim.collisions import disc_contacts

    rng = np.random.default_rng(0)
    for radius in (0.25, 0.3, 1.0 / 3.0, 7.1):
        n = 40
        centre = rng.uniform(-1e3, 1e3, (n // 2, 2))
        angle = rng.uniform(0, 2 * np.pi, n // 2)
        gap = 2 * radius * (1 + rng.integers(-4, 5, n // 2) * 2.0**-52)
        other = centre + gap[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
        positions = np.empty((n, 2))
        positions[0::2], positions[1::2] = centre, other
        pairs = [(2 * k, 2 * k + 1) for k in range(n // 2)]
        touch = disc_contacts(positions[None], np.array([(0, i, j) for i, j in pairs]), radius)
        ours = {p for p, t in zip(pairs, touch) if t}
        theirs = {p for p in PymunkReference(n, radius, []).contacts(positions) if p in pairs}
        assert ours == theirs and 0 < len(ours) < n // 2


@pytest.mark.parametrize("seed", range(4))
def test_skipped_collision_checks_never_miss_a_contact(seed):
    # conservative advancement skips the broad phase while no pair can have closed its gap;
    # the reference asks pymunk about every pair and every obstacle after every step
    box = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) * 0.7 + 2.0
    n, radius = 12, 0.3
    speeds = np.linspace(0.5, 2.0, n)
    env = formation_v0.parallel_env(
        n_agents=n,
        formation="circle",
        speed=speeds,
        radius=0.5,
        dt=0.1,
        collision_radius=radius,
        obstacles=[box],
        start_region=(-3, 3, -3, 3),
        min_separation=0.65,
        arrival_time=40.0,
    )
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    reference = PymunkReference(n, radius, [box])
    reference.update(env.poses[:, :2])  # contacts at the start do not count
    counted = began = 0
    skipped = 0
    while env.agents:
        before = env.task.collisions.clearance[0] - env.task.collisions.closing_speed[0] * 0.1
        _, _, _, _, infos = env.step({a: rng.uniform(-1, 1, 1) for a in env.agents})
        skipped += before > 0 and not env.task.collisions.touching[0]
        began += reference.update(env.poses[:, :2])
        counted = infos["vehicle_0"]["collisions"]
        assert counted == began
    assert began >= 3 and skipped > 50  # contacts happened, and many steps were skipped


def test_sort_and_sweep_finds_the_pairs_of_the_full_square():
    from dubins_env.sim.collisions import _square, _sweep

    rng = np.random.default_rng(0)
    for trial in range(200):
        e, n, half = int(rng.integers(1, 4)), int(rng.integers(2, 150)), rng.uniform(0.5, 30.0)
        pos = rng.uniform(-half, half, (e, n, 2))
        if trial % 3 == 0:
            pos[..., 0] *= 0.01  # a column: the sweep must pick the other axis
        if trial % 5 == 0:
            pos[:, : n // 2] = pos[:, :1]  # coincident vehicles
        full, pairs = _square(pos, 0.5)
        capped, swept = _sweep(pos, 0.5)
        assert [tuple(p) for p in pairs] == [tuple(p) for p in swept]
        assert capped == pytest.approx(np.minimum(full, 0.5), abs=1e-12)  # a lower bound, exact below reach


def test_the_grid_gives_the_sweeps_pairs_and_clearance_to_the_bit():
    # large fleets take their pairs from a grid; the sweep stays for crowded ones, and the
    # two must agree exactly (pairs, order, clearance): spread, thin, coincident, far from
    # the origin, on a lattice (distances exactly at the cut, vehicles on cell edges)
    from dubins_env.sim.collisions import _grid, _sweep, broad_phase

    rng = np.random.default_rng(1)
    used = crowded = 0
    for trial in range(300):
        e, n, half = int(rng.integers(1, 4)), int(rng.integers(2, 400)), rng.uniform(0.5, 60.0)
        pos = rng.uniform(-half, half, (e, n, 2))
        if trial % 3 == 0:
            pos[..., 0] *= 0.01
        if trial % 5 == 0:
            pos[:, : n // 2] = pos[:, :1]
        if trial % 7 == 0:
            pos += 1e4
        if trial % 11 == 0:
            pos = np.round(pos)
        reach = float(rng.choice([0.25, 0.5, 1.0, 2.0]))
        swept = _sweep(pos, reach)
        gridded = _grid(pos, reach)
        if gridded is None:
            crowded += 1
            continue
        used += 1
        assert np.array_equal(gridded[0], swept[0]) and np.array_equal(gridded[1], swept[1])
    assert used > 200 and crowded > 10
    # broad_phase with a crowd: the sweep's answer, through the same call
    pos = np.zeros((1, 300, 2))
    pos[0, :, 0] = np.arange(300) * 1e-3
    assert _grid(pos, 2 * 0.5 * (1 + 1e-9) + 1e-12) is None
    pairs, _, clearance = broad_phase(pos, 0.5, np.zeros((0, 4)))
    assert len(pairs) == 300 * 299 // 2 and clearance[0] <= 0


def test_near_misses_among_the_candidates_are_not_contacts():
    # candidates the broad phase lets through that do not touch: a disc by a box corner
    # (bounding boxes overlap) and a pair a hair further apart than two radii
    from dubins_env.sim.collisions import Collisions, broad_phase, obstacle_boxes

    box = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    positions = np.array([[-0.2, -0.2], [5.0, 5.0], [5.5 + 1e-12, 5.0]])
    pairs, near, clearance = broad_phase(positions[None], 0.25, obstacle_boxes([box]))
    assert pairs.tolist() == [[0, 1, 2]] and near.tolist() == [[0, 0, 0]] and clearance[0] <= 0
    contacts = Collisions(1, 3, 0.25, [box], np.array([1.0]))
    contacts.reset(0)
    assert list(contacts.began(positions[None], np.array([0]))) == [0] and contacts.contacts(0) == []
    positions[0] = (-0.1, 0.5)  # now it touches the box's left side
    assert list(contacts.began(positions[None], np.array([0]))) == [1] and contacts.contacts(0) == [(0, -1)]


def test_the_obstacle_world_holds_only_the_obstacles():
    # pymunk's tree keeps every overlapping pair of shapes (20,000 discs at one point took
    # 10 GB): vehicles are not in the space; one probe disc is placed for each query
    from dubins_env.sim.collisions import Collisions

    box = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    contacts = Collisions(4, 20_000, 0.25, [box, box + 3.0], np.ones(4))
    assert len(contacts.world.space.shapes) == 2
    assert contacts.world.touching((1.2, 0.5)) == [0] and contacts.world.touching((1.3, 0.5)) == []
    assert Collisions(4, 6, 0.25, [], np.ones(4)).world is None


def test_vector_env_contacts_match_pymunk_in_every_env_across_resets():
    # all envs' contacts in one array of keys, autoresets, an obstacle and the per-vehicle
    # hits of collision_penalty, against pymunk asked about every pair of every env
    from dubins_env.envs.formation_vector import FormationVectorEnv

    box = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) * 0.5 + 1.0
    num_envs, n, radius, penalty = 8, 6, 0.35, 2.0
    envs = FormationVectorEnv(
        num_envs,
        n,
        collision_radius=radius,
        obstacles=[box],
        start_region=(-3, 3, -3, 3),
        min_separation=0.75,
        collision_penalty=penalty,
        max_cycles=40,
    )
    envs.reset(seed=3)
    references = [PymunkReference(n, radius, [box]) for _ in range(num_envs)]
    counted = np.zeros(num_envs, dtype=int)
    for e, ref in enumerate(references):
        ref.update(envs.poses[e, :, :2])  # contacts at the start do not count
    rng = np.random.default_rng(3)
    ended = np.zeros(num_envs, dtype=bool)
    contacts = resets = 0
    for _ in range(300):
        _, _, term, trunc, info = envs.step(rng.uniform(-1, 1, (num_envs, n)).astype(np.float32))
        for e, ref in enumerate(references):
            if ended[e]:  # NEXT_STEP autoreset: this step started a new episode
                ref.touching, counted[e] = set(), 0
                ref.update(envs.poses[e, :, :2])
                resets += 1
            else:
                now = ref.contacts(envs.poses[e, :, :2])
                began, ref.touching = now - ref.touching, now
                counted[e] += len(began)
                contacts += len(began)
                hits = np.zeros(n)
                for a, b in began:
                    hits[a] += 1
                    hits[b] += b >= 0
                if not term[e]:  # sparse reward: the penalty is all there is before the end
                    assert np.array_equal(info["agent_rewards"][e], -penalty * hits)
            assert info["collisions"][e] == counted[e]
        ended = term | trunc
    assert contacts >= 20 and resets >= 40


def test_the_collisions_object_counts_contacts_as_they_begin_and_skips_what_cannot_touch():
    from dubins_env.sim.collisions import Collisions

    contacts = Collisions(2, 2, 0.25, [], np.array([1.0, 1.0]))
    positions = np.zeros((2, 2, 2))
    positions[:, 1, 0] = [3.0, 0.4]  # env 0: 3 apart; env 1: already touching
    for e in (0, 1):
        contacts.reset(e)
    assert list(contacts.began(positions, np.array([0, 1]))) == [0, 1]
    assert contacts.clearance[0] == pytest.approx(2.5, rel=1e-8) and contacts.touching[1]
    # env 0 flies 1 time unit: it cannot have closed its 2.5 gap at closing speed 2, no check
    positions[0, 1, 0] = 0.1  # (a position the skipped check does not look at)
    assert list(contacts.began(positions, np.array([0]), np.array([1.0]))) == [0]
    assert contacts.clearance[0] == pytest.approx(0.5, rel=1e-8)
    # after another unit the gap may be used up: checked, and the contact begins
    assert list(contacts.began(positions, np.array([0]), np.array([1.0]))) == [1]
    # a contact in progress is not counted again; it ends when the discs part
    assert list(contacts.began(positions, np.array([0, 1]), np.array([0.01, 0.01]))) == [0, 0]
    positions[1, 1, 0] = 5.0
    contacts.began(positions, np.array([1]), np.array([0.01]))
    assert not contacts.touching[1]
    off = Collisions(1, 2, 0.0, [], np.array([1.0]))
    assert list(off.began(positions[:1], np.array([0]))) == [0] and off.world is None


def test_obstacles_may_have_different_numbers_of_vertices():
    triangle = [[2.0, -1.0], [3.0, 0.0], [2.0, 1.0]]
    square = [[-3.0, -1.0], [-2.0, -1.0], [-2.0, 1.0], [-3.0, 1.0]]
    env = formation_v0.parallel_env(
        n_agents=1, formation=np.array([[10.0, 0.0, 0.0]]), obstacles=[triangle, square], arrival_time=5.0
    )
    env.reset(seed=0, options={"starts": np.array([[0.0, 0.0, 0.0]])})
    while env.agents:
        _, _, _, _, infos = env.step({a: np.zeros(1) for a in env.agents})
    assert infos["vehicle_0"]["collisions"] == 1  # through the triangle


def test_the_collisions_object_keeps_the_episode_counts_and_each_vehicles_hits():
    from dubins_env.sim.collisions import Collisions

    box = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    contacts = Collisions(2, 3, 0.25, [box], np.array([1.0, 1.0]), track_hits=True)
    positions = np.array([[[5.0, 5.0], [5.4, 5.0], [-3.0, 0.0]], [[-9.0, 0.0], [9.0, 0.0], [0.0, 9.0]]])
    contacts.reset(np.array([0, 1]))
    # contacts at the start of an episode are not counted
    assert list(contacts.began(positions, np.array([0, 1]), count=False)) == [1, 0]
    assert contacts.counts.tolist() == [0, 0] and not contacts.hits.any()
    positions[0, 0] = (5.0, -5.0)  # the pair parts
    positions[0, 2] = (-0.1, 0.5)  # vehicle 2 touches the box
    positions[1, 0] = positions[1, 1] = (3.0, 3.0)  # env 1: vehicles 0 and 1 meet
    assert list(contacts.began(positions, np.array([0, 1]), np.array([20.0, 20.0]))) == [1, 1]  # long enough to meet
    assert contacts.counts.tolist() == [1, 1]
    assert contacts.hits.tolist() == [[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]]  # an obstacle contact hits one vehicle
    # the next check holds only what began in it; the counts go on
    positions[0, 0] = (5.4, 5.0)  # vehicles 0 and 1 meet again
    assert list(contacts.began(positions, np.array([0]), np.array([20.0]))) == [1]
    assert contacts.counts.tolist() == [2, 1] and contacts.hits[0].tolist() == [1.0, 1.0, 0.0]
    contacts.reset(0)
    assert contacts.counts.tolist() == [0, 1] and not contacts.hits[0].any()
    assert Collisions(1, 2, 0.25, [], np.array([1.0])).hits is None  # not tracked unless asked


def _disc_touches_polygon(c, r, poly) -> bool:
    """Reference: a disc touches a simple polygon when its centre is inside or an edge is nearer than r."""
    x, y = c
    inside = False
    for (x1, y1), (x2, y2) in zip(poly, np.roll(poly, -1, axis=0)):
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
        d = np.array([x2 - x1, y2 - y1])
        t = np.clip(np.dot([x - x1, y - y1], d) / max(np.dot(d, d), 1e-300), 0.0, 1.0)  # a repeated vertex: a point
        if np.hypot(x - x1 - t * d[0], y - y1 - t * d[1]) < r:
            return True
    return inside


CONCAVE = {
    "L": [[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]],
    "U clockwise": [[0.0, 0.0], [0.0, 3.0], [1.0, 3.0], [1.0, 1.0], [2.0, 1.0], [2.0, 3.0], [3.0, 3.0], [3.0, 0.0]],
    "star": [
        [np.cos(a) * (2.0 if k % 2 == 0 else 0.7), np.sin(a) * (2.0 if k % 2 == 0 else 0.7)]
        for k, a in enumerate(np.linspace(0.0, 2 * np.pi, 10, endpoint=False))
    ],
}


@pytest.mark.parametrize("name", sorted(CONCAVE))
def test_concave_obstacles_are_exact_not_their_convex_hull(name):
    from dubins_env.sim.collisions import ObstacleWorld

    poly = np.array(CONCAVE[name])
    world = ObstacleWorld(0.25, [poly])
    rng = np.random.default_rng(5)
    lo, hi = poly.min(axis=0) - 0.5, poly.max(axis=0) + 0.5
    points = rng.uniform(lo, hi, size=(2000, 2))
    agree = [bool(world.touching(p)) == _disc_touches_polygon(p, 0.25, poly) for p in points]
    margin = [abs(min(np.hypot(*(p - v)) for v in poly) - 0.25) > 1e-9 for p in points]  # away from ties
    assert all(a for a, m in zip(agree, margin) if m)
    assert world.touching((poly[:, 0].mean(), 10.0)) == []


def test_a_vehicle_in_the_notch_of_an_l_shaped_wall_touches_nothing():
    wall = CONCAVE["L"]
    env = formation_v0.parallel_env(
        n_agents=1, formation=np.array([[1.5, 1.5, 0.0]]), obstacles=[wall], arrival_time=2.0, collision_radius=0.25
    )
    # straight into the notch, down its diagonal: into the convex hull, never nearer the wall than 0.58
    env.reset(seed=0, options={"starts": np.array([[3.0, 3.0, -0.75 * np.pi]])})
    while env.agents:
        _, _, _, _, infos = env.step({"vehicle_0": np.zeros(1)})
    assert env.task.fleet.poses[0, 0, 0] == pytest.approx(3.0 - np.sqrt(2.0))
    assert infos["vehicle_0"]["collisions"] == 0  # one contact was counted against the convex hull


@pytest.mark.parametrize(
    "poly, message",
    [
        ([[0, 0], [2, 2], [2, 0], [0, 2]], "edges 0 and 2 cross"),  # a bow tie
        ([[0, 0], [4, 0], [4, 4], [0, 4], [2, 0]], "must be a simple polygon"),  # a vertex on an edge
        ([[0, 0], [1, 1], [2, 2]], "positive area"),
        # a sliver: positive area (about 1e-210), flat to within rounding; pymunk missed a disc on it
        ([[0, -1.35e-257], [-1, 1], [-1.35e-257, 2.29e-210]], "at most 1e-12 of its size squared"),
        ([[0, 0], [2, 0], [1, 1e-12]], "at most 1e-12 of its size squared"),
    ],
)
def test_self_intersecting_and_flat_obstacles_are_refused(poly, message):
    with pytest.raises(ValueError, match=message):
        formation_v0.parallel_env(obstacles=[poly])


def test_a_thin_polygon_above_the_flatness_bound_is_kept_and_touched_exactly():
    from dubins_env.sim.collisions import ObstacleWorld, check_obstacles

    (thin,) = check_obstacles([[[0, 0], [2, 0], [1, 1e-11]]])  # area 1e-11, above 1e-12 * 2^2
    world = ObstacleWorld(0.25, [thin])
    for point in [(1.0, 0.2), (1.0, -0.2), (1.0, 0.3), (2.2, 0.0), (2.3, 0.0), (-0.2, 0.1)]:
        assert bool(world.touching(point)) == _disc_touches_polygon(point, 0.25, thin), point


def test_ear_triangles_tile_a_concave_polygon_exactly():
    from dubins_env.sim.collisions import ear_triangles, signed_area

    for name, poly in CONCAVE.items():
        ccw = np.array(poly) if signed_area(np.array(poly)) > 0 else np.array(poly)[::-1]
        tris = ear_triangles(ccw)
        assert len(tris) == len(ccw) - 2, name
        assert sum(signed_area(ccw[list(t)]) for t in tris) == pytest.approx(signed_area(ccw), rel=1e-12)
        assert all(signed_area(ccw[list(t)]) > 0 for t in tris)
    # a vertex in line with its neighbours is dropped, not made a flat triangle
    with_collinear = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 1.0], [0.0, 2.0]])
    assert all(signed_area(with_collinear[list(t)]) > 0 for t in ear_triangles(with_collinear))
