"""Quadrotor in PyBullet (3D specs): a rigid body driven by four rotor thrusts and a yaw torque.

Constants are the Crazyflie 2.x (as in gym-pybullet-drones' ``cf2x.urdf``):

=====================  ==========================  ==========================================
``MASS``               0.027 kg
``ARM``                0.0397 m                    rotor distance from the centre (X layout)
``INERTIA``            (1.4e-5, 1.4e-5, 2.17e-5)   kg m^2, principal
``KM_OVER_KF``         0.0251 m                    yaw torque per newton of rotor thrust
``THRUST_TO_WEIGHT``   2.25                        -> ``F_MAX`` = 0.149 N per rotor
=====================  ==========================  ==========================================

The collision shape is a sphere of the spec's robot radius (the planner's robot); its inertia is
overridden with ``INERTIA``; PyBullet's default linear/angular damping is switched off; gravity
9.81 m/s^2. Physics step ``PHYS_DT = 1/240 s``; control period ``DT = SUBSTEPS * PHYS_DT = 1/30 s``
(``SUBSTEPS = 8``).

Action ``a`` in [-1, 1]^4 (clipped): desired velocity ``(a0, a1) * VXY_MAX``, ``a2 * VZ_MAX`` (world
frame) and yaw rate ``a3 * YAW_RATE_MAX``. An internal controller, run every physics step (part of
the dynamics unknown to the learner), turns it into rotor thrusts:

1. velocity P loop: ``acc = KV (v_d - v)``, ``|acc| <= A_MAX``; ``F = m (acc + g e3)`` with the tilt
   limited to ``TILT_MAX``;
2. geometric attitude control (Lee et al. 2010) on SO(3) toward ``b3_d = F/|F|`` and the integrated
   yaw setpoint: ``tau = -K_R e_R - K_W e_W + w x J w``; collective thrust ``T = F . b3``;
3. mixer: ``(T, tau)`` -> four rotor thrusts (inverse allocation matrix), each clipped to
   ``[0, F_MAX]``; each thrust is applied with ``applyExternalForce`` at its rotor (body frame) and the
   rotors' drag torque ``KM_OVER_KF * sum(s_i f_i)`` about the body z axis with ``applyExternalTorque``
   (given in the world frame).

Collisions: PyBullet contacts of the sphere with obstacle bodies after every physics step;
leaving the bounds (the floor included) counts as a collision.

``dynamics`` (``envs.dynamics.DroneDynamics``) perturbs what the learner does not know: the true
mass (the controller's feed-forward keeps ``MASS``), air drag, a steady wind and a turned frame of
the velocity loop (``heading_bias``).
"""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pybullet as p

from .dynamics import DroneDynamics
from .world import SegmentEnv

MASS = 0.027
ARM = 0.0397
INERTIA = np.array([1.4e-5, 1.4e-5, 2.17e-5])
KM_OVER_KF = 7.94e-12 / 3.16e-10
THRUST_TO_WEIGHT = 2.25
G = 9.81
F_MAX = THRUST_TO_WEIGHT * MASS * G / 4.0

PHYS_DT = 1.0 / 240.0
SUBSTEPS = 8
DT = SUBSTEPS * PHYS_DT

VXY_MAX = 1.0         # m/s
VZ_MAX = 0.5          # m/s
YAW_RATE_MAX = 1.5    # rad/s
W_NORM = 10.0         # rad/s, angular-rate normaliser in the observation
KV = 4.0              # 1/s
A_MAX = 6.0           # m/s^2
TILT_MAX = math.radians(35.0)
_WN_RP, _WN_Y, _ZETA = 25.0, 8.0, 0.8
K_R = INERTIA * np.array([_WN_RP**2, _WN_RP**2, _WN_Y**2])
K_W = INERTIA * 2 * _ZETA * np.array([_WN_RP, _WN_RP, _WN_Y])

_S = ARM / math.sqrt(2.0)
ROTOR_POS = np.array([[_S, -_S], [-_S, -_S], [-_S, _S], [_S, _S]])  # x, y (body), Crazyflie X layout
ROTOR_SPIN = np.array([-1.0, 1.0, -1.0, 1.0])                     # sign of each rotor's drag torque
_ALLOC = np.vstack([np.ones(4), ROTOR_POS[:, 1], -ROTOR_POS[:, 0], KM_OVER_KF * ROTOR_SPIN])
_ALLOC_INV = np.linalg.inv(_ALLOC)
# The same constants as floats, for the controller that runs every physics step.
_ALLOC_INV_ROWS = tuple(tuple(float(x) for x in row) for row in _ALLOC_INV)
_ROTOR_AT = tuple((float(x), float(y), 0.0) for x, y in ROTOR_POS)
_J, _KR, _KW = (tuple(float(x) for x in a) for a in (INERTIA, K_R, K_W))
_FZ_MIN = 0.1 * MASS * G
_TAN_TILT = math.tan(TILT_MAX)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class DroneEnv(SegmentEnv):
    """Observation (float32 in [-1, 1], then ``reward.extra()``), 15 components:

    ``[pos (3, normalised to the bounds), vel / (2 VXY_MAX) (3, world), R[:, 0] (3), R[:, 1] (3),
    body rates / W_NORM (3)]`` where R is the body-to-world rotation (its first two columns fix it).
    """

    robot_name = "drone"
    state_dim = 15
    action_dim = 4
    #: what each observed state component and action component is (``observation_layout``, export)
    state_names = ("x, normalised to [-1, 1] over the workspace bounds", "y, normalised likewise",
                   "z, normalised likewise", "vx / 2 (m/s, world)", "vy / 2", "vz / 2",
                   "R[0][0] (body-to-world rotation, first column)", "R[1][0]", "R[2][0]",
                   "R[0][1] (second column)", "R[1][1]", "R[2][1]",
                   "body rate x / 10 (rad/s)", "body rate y / 10", "body rate z / 10")
    action_names = ("vx command / VXY_MAX (1 m/s, world frame)", "vy command / VXY_MAX",
                    "vz command / VZ_MAX (0.5 m/s)", "yaw-rate command / YAW_RATE_MAX (1.5 rad/s)")
    v_max = VXY_MAX
    dt = DT
    gravity = G
    time_step = PHYS_DT

    def __init__(self, spec, segment, reward=None, **kw):
        super().__init__(spec, segment, reward, **kw)
        if self.dim != 3:
            raise ValueError(f"the drone needs a 3D spec, got dimension {self.dim}")
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.yaw_d = 0.0
        self.thrusts = (0.0, 0.0, 0.0, 0.0)    # the last rotor thrusts (N)
        self._bounds = (tuple(map(float, self.world.bounds[:, 0])), tuple(map(float, self.world.bounds[:, 1])))
        self._read()

    def _make_robot(self) -> int:
        c = self.world.client
        r = self.world.robot_radius
        col = p.createCollisionShape(p.GEOM_SPHERE, radius=r, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_SPHERE, radius=r, rgbaColor=(0.9, 0.15, 0.1, 1), physicsClientId=c)
        # the true mass and inertia (dynamics.mass); the controller keeps the nominal MASS
        m = self.dynamics.mass
        b = p.createMultiBody(MASS * m, col, vis, basePosition=[0, 0, 1], physicsClientId=c)
        p.changeDynamics(b, -1, localInertiaDiagonal=(INERTIA * m).tolist(), linearDamping=0.0,
                         angularDamping=0.0, physicsClientId=c)
        d: DroneDynamics = self.dynamics
        self._drag = MASS * m * d.drag       # N per m/s of air speed
        self._wind = d.wind
        self._turn = (math.cos(d.heading_bias), math.sin(d.heading_bias)) if d.heading_bias else None
        return b

    def _collides_at(self, x) -> bool:
        c = self.world.client
        p.resetBasePositionAndOrientation(self.robot, list(map(float, x)), [0, 0, 0, 1], physicsClientId=c)
        p.performCollisionDetection(physicsClientId=c)
        return self.world.in_contact(self.robot)

    def _place(self, x0, options) -> None:
        c = self.world.client
        base = self._base_heading(x0)
        yaw = float(options.get("yaw", base + self.np_random.uniform(-self.heading_noise, self.heading_noise)))
        s = self.vel_scale
        v0 = np.asarray(options.get("v", self.np_random.uniform(-s, s, 3) * np.array([VXY_MAX, VXY_MAX, VZ_MAX])))
        w0 = np.asarray(options.get("omega", self.np_random.uniform(-s, s, 3) * 0.5))
        q = options.get("orientation", p.getQuaternionFromEuler([0.0, 0.0, yaw]))
        p.resetBasePositionAndOrientation(self.robot, list(map(float, x0)), list(map(float, q)), physicsClientId=c)
        p.resetBaseVelocity(self.robot, v0.tolist(), w0.tolist(), physicsClientId=c)
        self.yaw_d = yaw
        self._read()

    def _moving_options(self, direction, speed: float, heading_noise: float) -> dict:
        yaw = math.atan2(direction[1], direction[0]) if np.linalg.norm(direction[:2]) > 1e-9 else 0.0
        turn = float(self.np_random.uniform(-heading_noise, heading_noise))
        yaw += turn
        c, s = math.cos(turn), math.sin(turn)      # the velocity turns with the heading
        v = np.array([c * direction[0] - s * direction[1], s * direction[0] + c * direction[1], direction[2]])
        v = v * speed * VXY_MAX
        v[2] = float(np.clip(v[2], -VZ_MAX, VZ_MAX))
        return {"yaw": yaw, "v": v.tolist(), "omega": [0.0, 0.0, 0.0],
                "orientation": list(p.getQuaternionFromEuler([0.0, 0.0, yaw]))}

    def _state_options(self) -> dict:
        c = self.world.client
        _pos, q = p.getBasePositionAndOrientation(self.robot, physicsClientId=c)
        v, w = p.getBaseVelocity(self.robot, physicsClientId=c)
        return {"orientation": list(q), "v": list(v), "omega": list(w), "yaw": float(self.yaw_d)}

    def _read(self) -> None:
        c = self.world.client
        pos, q = p.getBasePositionAndOrientation(self.robot, physicsClientId=c)
        v, w = p.getBaseVelocity(self.robot, physicsClientId=c)
        r = p.getMatrixFromQuaternion(q)               # row-major 3 x 3, body to world
        self._pos, self._r, self._v = pos, r, v
        self._w = (r[0] * w[0] + r[3] * w[1] + r[6] * w[2],     # R^T w: body rates
                   r[1] * w[0] + r[4] * w[1] + r[7] * w[2],
                   r[2] * w[0] + r[5] * w[1] + r[8] * w[2])

    # The state as arrays, built when asked for (once per env step, not per physics step).
    @property
    def p(self) -> np.ndarray:
        """Position (world)."""
        return np.array(self._pos)

    @property
    def R(self) -> np.ndarray:
        """Body-to-world rotation."""
        return np.array(self._r).reshape(3, 3)

    @property
    def vel(self) -> np.ndarray:
        """Linear velocity (world)."""
        return np.array(self._v)

    @property
    def w_body(self) -> np.ndarray:
        """Angular velocity (body frame)."""
        return np.array(self._w)

    def _control(self, v_d, r_d: float) -> tuple[float, float, float, float]:
        """Rotor thrusts (N) for the commanded velocity and yaw rate (the module doc's steps 1-3).

        Written out on floats: it runs every physics step (8 per env step), and NumPy's per-call
        cost on 3-vectors (``np.cross`` above all) made it 2/3 of a drone env step.
        tests/python/test_envs.py checks it against the same controller in NumPy."""
        r = self._r
        vx, vy, vz = self._v
        ax, ay, az = KV * (v_d[0] - vx), KV * (v_d[1] - vy), KV * (v_d[2] - vz)
        na = math.sqrt(ax * ax + ay * ay + az * az)
        if na > A_MAX:
            s = A_MAX / na
            ax, ay, az = ax * s, ay * s, az * s
        fx, fy, fz = MASS * ax, MASS * ay, MASS * (az + G)
        fxy = math.hypot(fx, fy)
        lim = max(fz, _FZ_MIN) * _TAN_TILT
        if fxy > lim:
            fx, fy = fx * lim / fxy, fy * lim / fxy
        fz = max(fz, _FZ_MIN)
        nf = math.sqrt(fx * fx + fy * fy + fz * fz)
        b3x, b3y, b3z = fx / nf, fy / nf, fz / nf
        yaw = math.atan2(r[3], r[0])
        self.yaw_d = yaw + max(-0.5, min(0.5, _wrap(self.yaw_d + r_d * PHYS_DT - yaw)))
        cy, sy = math.cos(self.yaw_d), math.sin(self.yaw_d)
        b2x, b2y, b2z = -b3z * sy, b3z * cy, b3x * sy - b3y * cy          # b3 x (cos, sin, 0)
        n2 = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
        b2x, b2y, b2z = b2x / n2, b2y / n2, b2z / n2
        b1x, b1y, b1z = b2y * b3z - b2z * b3y, b2z * b3x - b2x * b3z, b2x * b3y - b2y * b3x   # b2 x b3
        # R's columns c0, c1, c2; e_R = vee(Rd^T R - R^T Rd) / 2 with Rd = [b1 b2 b3]
        c0x, c0y, c0z, c1x, c1y, c1z, c2x, c2y, c2z = r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]
        e0 = 0.5 * ((b3x * c1x + b3y * c1y + b3z * c1z) - (c2x * b2x + c2y * b2y + c2z * b2z))
        e1 = 0.5 * ((b1x * c2x + b1y * c2y + b1z * c2z) - (c0x * b3x + c0y * b3y + c0z * b3z))
        e2 = 0.5 * ((b2x * c0x + b2y * c0y + b2z * c0z) - (c1x * b1x + c1y * b1y + c1z * b1z))
        wx, wy, wz = self._w
        jx, jy, jz = _J[0] * wx, _J[1] * wy, _J[2] * wz
        t0 = -_KR[0] * e0 - _KW[0] * wx + (wy * jz - wz * jy)
        t1 = -_KR[1] * e1 - _KW[1] * wy + (wz * jx - wx * jz)
        t2 = -_KR[2] * e2 - _KW[2] * (wz - r_d) + (wx * jy - wy * jx)
        thrust = fx * c2x + fy * c2y + fz * c2z
        return tuple(min(max(m[0] * thrust + m[1] * t0 + m[2] * t1 + m[3] * t2, 0.0), F_MAX) for m in _ALLOC_INV_ROWS)

    def _advance(self, a: np.ndarray) -> bool:
        c = self.world.client
        vx, vy = a[0] * VXY_MAX, a[1] * VXY_MAX
        if self._turn is not None:            # dynamics.heading_bias: the loop's frame is turned
            cos_b, sin_b = self._turn
            vx, vy = cos_b * vx - sin_b * vy, sin_b * vx + cos_b * vy
        v_d = np.array([vx, vy, a[2] * VZ_MAX])
        r_d = float(a[3]) * YAW_RATE_MAX
        collided = False
        (lo, hi), rr = self._bounds, self.world.robot_radius
        for _ in range(SUBSTEPS):
            f = self._control(v_d, r_d)
            self.thrusts = f
            for i in range(4):
                p.applyExternalForce(self.robot, -1, (0.0, 0.0, f[i]), _ROTOR_AT[i], p.LINK_FRAME, physicsClientId=c)
            tz = KM_OVER_KF * (-f[0] + f[1] - f[2] + f[3])                  # ROTOR_SPIN . f
            r = self._r
            p.applyExternalTorque(self.robot, -1, (r[2] * tz, r[5] * tz, r[8] * tz), p.WORLD_FRAME, physicsClientId=c)
            if self._drag:                       # air drag, relative to the wind
                v, w = self._v, self._wind
                p.applyExternalForce(self.robot, -1, tuple(-self._drag * (v[i] - w[i]) for i in range(3)), self._pos,
                                     p.WORLD_FRAME, physicsClientId=c)
            p.stepSimulation(physicsClientId=c)
            self._read()
            x, y, z = self._pos                  # World.out_of_bounds, on floats
            if (x - rr < lo[0] or x + rr > hi[0] or y - rr < lo[1] or y + rr > hi[1] or z - rr < lo[2]
                    or z + rr > hi[2] or self.world.in_contact(self.robot)):
                collided = True
                break
        return collided

    def _toward(self, rel: np.ndarray) -> np.ndarray:
        # Fly straight at the target at full speed, no yaw.
        u = rel / max(float(np.linalg.norm(rel)), 1e-9)
        return np.array([u[0], u[1], u[2] * VXY_MAX / VZ_MAX, 0.0])

    def _position(self) -> np.ndarray:
        return self.p.copy()

    def _state_obs(self) -> np.ndarray:
        r = self._r
        return np.concatenate([self._norm_pos(self.p), self.vel / (2 * VXY_MAX), (r[0], r[3], r[6]), (r[1], r[4], r[7]),
                               self.w_body / W_NORM]).astype(np.float32)
