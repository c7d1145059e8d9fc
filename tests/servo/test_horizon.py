"""The receding-horizon servo's program alone (drake_grasp.servo): it follows the
straight screw in free space, keeps within its speed and acceleration limits, keeps the
hand clear of the object and the table (checked with Drake's signed distances, an
oracle independent of the servo's own sampled distance), lets the goal's own contacts
come near, says when a part had to be let inside its margin, and moves the fingers
towards their goal at their top speed, within their limits, without closing them into
the object."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drake_grasp.config import ConfigError
from drake_grasp.grasping import support_plane
from drake_grasp.grasping.clearance import HandAndObject
from drake_grasp.objects import make_object
from drake_grasp.policy import FingerConfig, screw_step
from drake_grasp.servo import Goal, HorizonServo, ServoConfig, displacement

PERIOD = 0.01
SPEED, TURN = 0.15 * PERIOD, 0.8 * PERIOD          # the approach's step (m, rad)
PALM_DOWN = Rotation.from_euler("x", np.pi).as_matrix()


def pose(position, R=PALM_DOWN):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, position
    return T


def standing(obj):
    """T_WO of the object standing on the table (z = 0) at the origin."""
    T = np.eye(4)
    T[2, 3] = -support_plane(obj)[1]
    return T


def roll_out(servo, T_WH, goal, T_WO, ticks, q=(0.0, 0.0, 0.0, 0.0), object_velocity=(0.0,) * 6,
             stop=1e-4):
    """The commanded poses of ``ticks`` ticks of the servo towards ``goal`` (each tick's
    first step taken, as the sequencer does), and the plans."""
    poses, plans, velocity, warm = [T_WH], [], np.zeros(6), None
    for _ in range(ticks):
        plan = servo.plan(poses[-1], velocity, goal, T_WO, object_velocity, q, warm)
        velocity, warm = displacement(poses[-1], plan.T_WH_next) / PERIOD, plan.solution
        poses.append(plan.T_WH_next)
        plans.append(plan)
        if np.linalg.norm(poses[-1][:3, 3] - goal.T_WH_goal[:3, 3]) < stop:
            break
    return np.array(poses), plans


@pytest.fixture(scope="module")
def cylinder():
    obj = make_object("cylinder")
    return obj, HorizonServo(ServoConfig(), PERIOD, obj), standing(obj)


def test_in_free_space_it_follows_the_straight_screw_once_up_to_speed(cylinder):
    _, servo, T_WO = cylinder
    start = pose([0.3, 0.3, 0.3])
    end = pose([0.3, 0.2, 0.35], PALM_DOWN @ Rotation.from_euler("z", 0.4).as_matrix())
    poses, _ = roll_out(servo, start, Goal(end, SPEED, TURN), T_WO, 200)
    assert np.linalg.norm(poses[-1][:3, 3] - end[:3, 3]) < 1e-4
    turn = Rotation.from_matrix(poses[-1][:3, :3].T @ end[:3, :3]).magnitude()
    assert turn < 1e-3
    # On the straight line between the two, within a millimetre (the acceleration limits
    # are per axis, and clip the larger axis first as it speeds up).
    along = end[:3, 3] - start[:3, 3]
    off = poses[:, :3, 3] - start[:3, 3]
    off -= np.outer(off @ along / (along @ along), along)
    assert np.abs(off).max() < 1e-3
    # As fast as the straight screw but for the acceleration at the start and the end.
    straight, T = 0, start
    while True:
        T, reached = screw_step(T, end, SPEED, TURN, (1e-4, 1e-3))
        if reached:
            break
        straight += 1
    assert straight <= len(poses) <= straight + 15


def test_it_keeps_its_speed_and_acceleration_limits(cylinder):
    _, servo, T_WO = cylinder
    config = servo.config
    start, end = pose([0.3, 0.3, 0.3]), pose([0.3, 0.0, 0.3])
    poses, _ = roll_out(servo, start, Goal(end, SPEED, TURN), T_WO, 100)
    steps = np.diff(poses[:, :3, 3], axis=0)
    assert np.abs(steps).max() <= config.speed_margin * SPEED + 1e-6
    accelerations = np.diff(np.vstack([np.zeros(3), steps]), axis=0) / PERIOD ** 2
    assert np.abs(accelerations).max() <= config.acceleration * 1.01


def test_it_goes_round_an_object_the_straight_screw_runs_into(cylinder):
    obj, servo, T_WO = cylinder
    # The palm down, its fingers level with the cylinder's top half, the goal beyond it.
    start, end = pose([-0.15, 0.02, 0.20]), pose([0.15, 0.02, 0.20])
    oracle = HandAndObject(obj)

    def nearest(T_WH):                     # Drake's signed distance, hand to object
        return min(d for (_, other), d in oracle.distances(np.linalg.solve(T_WO, T_WH),
                                                           np.zeros(4), 0.1).items()
                   if other == "object")

    straight, T = [start], start
    for _ in range(200):
        T, _ = screw_step(T, end, SPEED, TURN, (0.0, 0.0))
        straight.append(T)
    assert min(nearest(T) for T in straight) < -0.002          # it would strike it
    poses, plans = roll_out(servo, start, Goal(end, SPEED, TURN), T_WO, 400)
    clearance = min(nearest(T) for T in poses[::5])
    assert clearance > servo.config.clearance - 0.003, clearance
    assert poses[-1][0, 3] > 0.0                          # and it got past the middle
    assert all(plan.success for plan in plans)


def test_it_keeps_the_hand_out_of_the_table_whatever_the_goal(cylinder):
    _, servo, T_WO = cylinder
    config = servo.config
    # A goal 2 mm above the table: the fingertips come down to it, less the tolerance; a
    # goal 8.6 cm into it: they stop at the tolerance.
    for depth, lowest_allowed in ((0.002, 0.002 - config.contact_tolerance),
                                  (-0.086, -config.contact_tolerance)):
        start = pose([0.25, 0.25, 0.16])
        low = servo.hand_points(start, np.zeros(4))[:, 2].min()
        end = pose([0.25, 0.25, 0.16 - low + depth])
        poses, _ = roll_out(servo, start, Goal(end, SPEED, TURN), T_WO, 200)
        lowest = min(servo.hand_points(T, np.zeros(4))[:, 2].min() for T in poses)
        assert lowest_allowed - 0.0005 < lowest < max(depth, lowest_allowed) + 0.0005


def test_the_goals_own_contacts_may_come_near(cylinder):
    _, servo, T_WO = cylinder
    # A goal that puts the palm's face 1 mm above the cylinder's top: allowed, by the
    # goal's own distance less the contact tolerance.
    top = -T_WO[2, 3] + make_object("cylinder").dimensions["height"]
    face = servo.hand_points(np.eye(4), np.zeros(4))[:, 2].max()
    end = pose([0.0, 0.0, top + face + 0.001])
    start = end.copy()
    start[2, 3] += 0.05
    poses, _ = roll_out(servo, start, Goal(end, SPEED, TURN), T_WO, 200)
    assert abs(poses[-1][2, 3] - end[2, 3]) < 2e-4


def test_a_part_inside_its_margin_is_reported_and_moved_out(cylinder):
    obj, servo, T_WO = cylinder
    # The palm lowered over the cylinder's rim until a part is 3 mm into it.
    for z in np.arange(0.30, 0.10, -0.001):
        T = pose([obj.dimensions["radius"], 0.0, z])
        phi, _ = servo._object_distance(servo.hand_points(T, np.zeros(4)), T_WO)
        if phi.min() < -0.003:
            break
    plan = servo.plan(T, np.zeros(6), Goal(T, SPEED, TURN), T_WO, np.zeros(6), np.zeros(4))
    assert plan.success and plan.slack > 0.001               # it says so
    poses, plans = roll_out(servo, T, Goal(T, SPEED, TURN), T_WO, 60, stop=-1.0)
    phi, _ = servo._object_distance(servo.hand_points(poses[-1], np.zeros(4)), T_WO)
    # Out to the contact tolerance, though the goal is inside.
    assert phi.min() > -servo.config.contact_tolerance - 0.0005
    assert plans[-1].slack < plan.slack


def test_the_goal_moves_with_the_object():
    obj = make_object("box")
    servo = HorizonServo(ServoConfig(), PERIOD, obj)
    T_WO = standing(obj)
    end = pose([0.3, 0.3, 0.3])
    velocity = np.r_[0.03, 0.0, 0.0, np.zeros(3)]
    reference = servo.reference(end, Goal(end, SPEED, TURN), T_WO, velocity)
    # At the goal already, it moves along with it at 3 cm/s.
    assert np.allclose(reference[:, 0], 0.03 * PERIOD * np.arange(1, 11))
    assert np.allclose(reference[:, 1:], 0.0)


def test_the_fingers_go_to_their_goal_at_their_top_speed_within_their_limits(cylinder):
    _, servo, T_WO = cylinder
    T = pose([0.3, 0.3, 0.3])                                   # far from the cylinder
    goal = Goal(T, SPEED, TURN, q_goal=np.array([0.5, 3.0, 1.0, 0.2]))
    q, rate, joints = np.zeros(4), np.zeros(4), [np.zeros(4)]
    for _ in range(200):
        plan = servo.plan(T, np.zeros(6), goal, T_WO, np.zeros(6), q, None, q, rate)
        rate, q = (plan.joints[0] - q) / PERIOD, plan.joints[0]
        joints.append(q)
    joints = np.array(joints)
    top = np.array(FingerConfig().max_speed) * PERIOD
    assert np.all(np.abs(np.diff(joints, axis=0)) <= top * 1.002)    # OSQP's eps_rel
    upper = servo.kinematics.params.upper_limits
    np.testing.assert_allclose(joints[-1], [0.5, upper[1], 1.0, 0.2], atol=1e-4)
    # Up to speed at once but for the effort of the first step: the inner joint of
    # finger 1 takes a tick or two longer than at top speed throughout.
    ticks = np.argmax(joints[:, 1] >= upper[1] - 1e-4)
    assert ticks <= np.ceil(upper[1] / top[1]) + 2
    # Without a finger goal they are held.
    plan = servo.plan(T, np.zeros(6), Goal(T, SPEED, TURN), T_WO, np.zeros(6), q)
    np.testing.assert_array_equal(plan.joints, np.tile(q, (servo.config.steps, 1)))


def test_the_parts_jacobians_move_the_points_as_the_joints_do(cylinder):
    _, servo, _ = cylinder
    T = pose([0.1, -0.2, 0.3], Rotation.from_euler("xyz", [2.5, 0.3, -0.7]).as_matrix())
    q, dq = np.array([0.4, 0.9, 0.6, 1.2]), np.array([1.0, -2.0, 1.5, 0.5]) * 1e-3
    index = np.arange(0, len(servo.hand_points(T, q)), 7)
    J = servo.point_jacobians(T, q, index)
    moved = HorizonServo(servo.config, PERIOD, make_object("cylinder")).hand_points(
        T, q + dq, index) - servo.hand_points(T, q, index)
    # A millimetre-radian step: first order to within its square times the reach.
    np.testing.assert_allclose(J @ dq, moved, atol=0.15 * 1e-5)
    assert np.abs(moved).max() > 1e-4                           # the step moves them


def test_the_fingers_do_not_close_into_the_object():
    obj = make_object("sphere")
    servo = HorizonServo(ServoConfig(), PERIOD, obj)
    oracle = HandAndObject(obj)
    # The palm down, the sphere under it between the open fingers; the fingers' goal
    # closes them through it.
    T = pose([0.0, 0.0, 0.3])
    T_WO = np.eye(4)
    T_WO[:3, 3] = T[:3, :3] @ [0.0, 0.0, 0.13] + T[:3, 3]
    q_goal = np.array([0.0, 1.8, 1.8, 1.8])

    def nearest(T_WH, q):                  # Drake's signed distance, hand to object
        return min(d for (_, other), d in oracle.distances(np.linalg.solve(T_WO, T_WH), q,
                                                           0.1).items() if other == "object")

    assert nearest(T, q_goal) < -0.01                           # the goal is inside
    goal = Goal(T, SPEED, TURN, q_goal=q_goal)
    poses, joints, plans = [T], [np.zeros(4)], []
    velocity, rate, warm = np.zeros(6), np.zeros(4), None
    for _ in range(150):
        q = joints[-1]
        plan = servo.plan(poses[-1], velocity, goal, T_WO, np.zeros(6), q, warm, q, rate)
        velocity = displacement(poses[-1], plan.T_WH_next) / PERIOD
        rate, warm = (plan.joints[0] - q) / PERIOD, plan.solution
        poses.append(plan.T_WH_next)
        joints.append(plan.joints[0])
        plans.append(plan)
    distances = [nearest(T_WH, q) for T_WH, q in zip(poses[::5], joints[::5])]
    tolerance = servo.config.contact_tolerance
    assert min(distances) > -tolerance - 0.0005, min(distances)
    # They closed until they touched it (the goal's own contacts come to it).
    assert joints[-1][1:].min() > 0.8 and distances[-1] < 0.003
    assert all(plan.success for plan in plans)


@pytest.mark.parametrize("text, message", [
    ({"steps": 1}, r"servo.steps must be an integer in \[2, 50\]"),
    ({"planner": "rrt"}, "servo.planner must be one of"),
    ({"clearance": -0.01}, r"servo.clearance must be in \[0, 0.05\] m"),
])
def test_bad_configs_name_the_field(text, message):
    with pytest.raises(ConfigError, match=message):
        HorizonServo(ServoConfig(**text), PERIOD, make_object("box"))
