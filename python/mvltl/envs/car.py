"""Dubins/unicycle car in PyBullet (2D specs).

State ``(x, y, theta, v, omega)``. Action ``a`` in [-1, 1]^2 (clipped):

* ``v_cmd = a[0] * V_MAX``     forward speed command, m/s (negative = reverse)
* ``w_cmd = a[1] * W_MAX``     turn-rate command, rad/s

First-order actuator lag (so v, omega are state): ``dv/dt = (v_cmd - v) / TAU_V``,
``domega/dt = (w_cmd - omega) / TAU_W``, integrated exactly over each substep; the pose follows the
unicycle ``dx = v cos theta, dy = v sin theta, dtheta = omega``, integrated exactly (an arc) with the
substep's mean v and omega. Control period ``DT = 0.1 s`` = ``SUBSTEPS = 4`` substeps of 25 ms.

The body is a PyBullet cylinder of the spec's robot radius (height ``CAR_HEIGHT``) at z = 0.5 m, moved
kinematically with ``resetBasePositionAndOrientation``; collisions are PyBullet's narrow phase
(``performCollisionDetection`` + ``getContactPoints``) of that cylinder against the obstacle bodies,
checked after every ``check_every`` substeps, chosen so that the car moves at most half its radius
between checks (no tunnelling through thin walls). Leaving the bounds counts as a collision.
"""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pybullet as p

from .dynamics import CarDynamics
from .world import PLANE_Z_2D, SegmentEnv

V_MAX = 1.0       # m/s
W_MAX = 2.0       # rad/s
TAU_V = 0.2       # s, speed lag time constant
TAU_W = 0.1       # s, turn-rate lag time constant
DT = 0.1          # s, control period
SUBSTEPS = 4      # integration substeps per control period
CAR_HEIGHT = 0.2  # m


class CarEnv(SegmentEnv):
    """Observation (float32, each in [-1, 1], then ``reward.extra()``):

    ``[2(x-xlo)/(xhi-xlo)-1, 2(y-ylo)/(yhi-ylo)-1, cos theta, sin theta, v/V_MAX, omega/W_MAX]``
    with v and omega as a sensor measures them (the ground speed along the heading and the real
    turn rate, under ``dynamics``: ``traction * v`` and ``omega + steering_bias``).

    ``dynamics`` (``envs.dynamics.CarDynamics``) perturbs the physics the learner does not know:
    slower actuators (``lag``), a steering bias, wheel slip (``traction``) and sideways sliding
    in turns (``slip``: the velocity points ``slip * turn rate`` rad outward of the heading).
    """

    robot_name = "car"
    state_dim = 6
    action_dim = 2
    #: what each observed state component and action component is (``observation_layout``, export)
    state_names = ("x, normalised to [-1, 1] over the workspace bounds", "y, normalised likewise",
                   "cos(heading)", "sin(heading)", "speed over the ground / V_MAX (1 m/s)",
                   "turn rate / W_MAX (2 rad/s)")
    action_names = ("speed command / V_MAX (1 m/s; negative: reverse)",
                    "turn-rate command / W_MAX (2 rad/s; positive: left)")
    v_max = V_MAX
    dt = DT

    def __init__(self, spec, segment, reward=None, **kw):
        super().__init__(spec, segment, reward, **kw)
        if self.dim != 2:
            raise ValueError(f"the car needs a 2D spec, got dimension {self.dim}")
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        h = DT / SUBSTEPS
        self.check_every = max(1, int(0.5 * self.world.robot_radius / (V_MAX * h)))
        self._h = h
        d: CarDynamics = self.dynamics
        self._av = math.exp(-h / (TAU_V * d.lag))
        self._aw = math.exp(-h / (TAU_W * d.lag))
        self.theta = 0.0
        self.v = 0.0
        self.omega = 0.0

    def _make_robot(self) -> int:
        c = self.world.client
        r = self.world.robot_radius
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=CAR_HEIGHT, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=CAR_HEIGHT, rgbaColor=(0.9, 0.15, 0.1, 1),
                                  physicsClientId=c)
        # a nose marker so the heading is visible in renders
        nose = p.createVisualShape(p.GEOM_BOX, halfExtents=[r * 0.5, r * 0.15, CAR_HEIGHT * 0.55],
                                   rgbaColor=(1, 1, 1, 1), physicsClientId=c)
        # mass > 0: Bullet does not test static-static pairs
        return p.createMultiBody(1.0, col, vis, basePosition=[0, 0, PLANE_Z_2D],
                                 linkMasses=[0.0], linkCollisionShapeIndices=[-1], linkVisualShapeIndices=[nose],
                                 linkPositions=[[r * 0.5, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
                                 linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
                                 linkParentIndices=[0], linkJointTypes=[p.JOINT_FIXED], linkJointAxis=[[0, 0, 1]],
                                 physicsClientId=c)

    def _set_pose(self, x: float, y: float, theta: float) -> None:
        q = (0.0, 0.0, math.sin(theta / 2), math.cos(theta / 2))
        p.resetBasePositionAndOrientation(self.robot, (x, y, PLANE_Z_2D), q, physicsClientId=self.world.client)

    def _hit(self) -> bool:
        p.performCollisionDetection(physicsClientId=self.world.client)
        return self.world.in_contact(self.robot)

    def _collides_at(self, x) -> bool:
        self._set_pose(float(x[0]), float(x[1]), 0.0)
        return self._hit()

    def _place(self, x0, options) -> None:
        self.pos = np.array(x0[:2], float)
        if "heading" in options:
            self.theta = float(options["heading"])
        else:
            self.theta = self._base_heading(self.pos) + float(self.np_random.uniform(-self.heading_noise, self.heading_noise))
        s = self.vel_scale
        self.v = float(options.get("v", self.np_random.uniform(-s, s) * V_MAX))
        self.omega = float(options.get("omega", self.np_random.uniform(-s, s) * W_MAX))
        self._set_pose(self.pos[0], self.pos[1], self.theta)

    def _moving_options(self, direction, speed: float, heading_noise: float) -> dict:
        heading = math.atan2(direction[1], direction[0]) + float(self.np_random.uniform(-heading_noise, heading_noise))
        return {"heading": heading, "v": speed * V_MAX, "omega": 0.0}

    def _state_options(self) -> dict:
        return {"heading": float(self.theta), "v": float(self.v), "omega": float(self.omega)}

    def _advance(self, a: np.ndarray) -> bool:
        v_cmd, w_cmd = float(a[0]) * V_MAX, float(a[1]) * W_MAX
        x, y, th = float(self.pos[0]), float(self.pos[1]), self.theta
        v, w, h = self.v, self.omega, self._h
        d: CarDynamics = self.dynamics
        for k in range(SUBSTEPS):
            v_new = v_cmd + (v - v_cmd) * self._av
            w_new = w_cmd + (w - w_cmd) * self._aw
            # the motion the ground allows: speed lost to slip, the steering's bias, sliding
            # outward in a turn (an arc whose chord is turned by -slip * turn rate)
            vm, wm = d.traction * 0.5 * (v + v_new), 0.5 * (w + w_new) + d.steering_bias
            beta = -d.slip * wm
            if abs(wm) > 1e-9:
                th_new = th + wm * h
                x += vm / wm * (math.sin(th_new + beta) - math.sin(th + beta))
                y -= vm / wm * (math.cos(th_new + beta) - math.cos(th + beta))
            else:
                th_new = th
                x += vm * h * math.cos(th)
                y += vm * h * math.sin(th)
            th = th_new
            v, w = v_new, w_new
            if (k + 1) % self.check_every == 0 or k == SUBSTEPS - 1:
                self._set_pose(x, y, th)
                if self._hit():
                    self.pos[:] = (x, y)
                    self.theta, self.v, self.omega = math.atan2(math.sin(th), math.cos(th)), v, w
                    return True
        self.pos[:] = (x, y)
        self.theta, self.v, self.omega = math.atan2(math.sin(th), math.cos(th)), v, w
        return False

    def _position(self) -> np.ndarray:
        return self.pos.copy()

    def _heading(self) -> float:
        return self.theta

    def _toward(self, rel: np.ndarray) -> np.ndarray:
        # Pure pursuit: turn toward the target, drive forward when roughly facing it.
        ang = math.atan2(rel[1], rel[0]) - self.theta
        ang = math.atan2(math.sin(ang), math.cos(ang))
        return np.array([max(-0.3, math.cos(ang)), 1.5 * ang])

    def _state_obs(self) -> np.ndarray:
        n = self._norm_pos(self.pos)
        d: CarDynamics = self.dynamics
        return np.array([n[0], n[1], math.cos(self.theta), math.sin(self.theta), d.traction * self.v / V_MAX,
                         (self.omega + d.steering_bias) / W_MAX], np.float32)
