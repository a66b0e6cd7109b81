"""The planner against pretouch.world: on the true surface of an object the first
candidate within the arm's reach is a grasp the simulated gripper holds. (On a Kinect
cloud the hidden back makes it fail: the thesis's point, measured by the framework.)"""

import numpy as np
import pytest

from pretouch import grasping
from pretouch.world import grasp, random_scene


def surface_points(world, index, n, rng):
    """``n`` points area-uniform on the object's mesh, above the table [m]."""
    tris = np.concatenate([v[t] for v, t in (world.world_mesh(index, p) for p in range(world.part_count(index)))])
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    k = rng.choice(len(tris), n, p=area / area.sum())
    u, v = rng.uniform(size=(2, n))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = tris[k]
    p = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    return p[p[:, 2] > world.table_height + 0.002]


def first_reachable(plan):
    for g in plan.grasps:
        if not grasping.reach_check(g.wrist) and not grasping.reach_check(g.pregrasp):
            return g
    return None


@pytest.mark.parametrize("kind", ["coke_bottle", "snapple_bottle", "lego_brick"])
def test_first_reachable_grasp_holds_the_object(kind):
    rng = np.random.default_rng(0)
    outcomes = []
    for seed in range(5):
        scene = random_scene(seed=seed, n_objects=1, target=kind, region=(-0.1, 0.1, -0.1, 0.1))
        world = scene.build_world()
        plan = grasping.plan_grasps(surface_points(world, 0, 5000, rng), collision_margin=0.01)
        g = first_reachable(plan)
        assert g is not None
        outcomes.append(grasp(world, g.wrist, 0, opening=0.09).outcome)
    assert outcomes == ["success"] * 5, outcomes


def test_without_a_margin_the_palm_touches_the_surface():
    # The original's deepest pose leaves the palm within one 5 mm step of the nearest
    # sampled point, which the simulator's exact mesh test calls a collision.
    rng = np.random.default_rng(0)
    scene = random_scene(seed=0, n_objects=1, target="coke_bottle", region=(-0.1, 0.1, -0.1, 0.1))
    world = scene.build_world()
    g = first_reachable(grasping.plan_grasps(surface_points(world, 0, 5000, rng)))
    r = grasp(world, g.wrist, 0, opening=0.09)
    assert r.outcome == "collision" and r.collision_box == "palm"
