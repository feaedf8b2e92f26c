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
"""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pybullet as p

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


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class DroneEnv(SegmentEnv):
    """Observation (float32 in [-1, 1], then ``reward.extra()``), 15 components:

    ``[pos (3, normalised to the bounds), vel / (2 VXY_MAX) (3, world), R[:, 0] (3), R[:, 1] (3),
    body rates / W_NORM (3)]`` where R is the body-to-world rotation (its first two columns fix it).
    """

    state_dim = 15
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
        self.thrusts = np.zeros(4)
        self._read()

    def _make_robot(self) -> int:
        c = self.world.client
        r = self.world.robot_radius
        col = p.createCollisionShape(p.GEOM_SPHERE, radius=r, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_SPHERE, radius=r, rgbaColor=(0.9, 0.15, 0.1, 1), physicsClientId=c)
        b = p.createMultiBody(MASS, col, vis, basePosition=[0, 0, 1], physicsClientId=c)
        p.changeDynamics(b, -1, localInertiaDiagonal=INERTIA.tolist(), linearDamping=0.0, angularDamping=0.0,
                         physicsClientId=c)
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

    def _state_options(self) -> dict:
        c = self.world.client
        _pos, q = p.getBasePositionAndOrientation(self.robot, physicsClientId=c)
        v, w = p.getBaseVelocity(self.robot, physicsClientId=c)
        return {"orientation": list(q), "v": list(v), "omega": list(w), "yaw": float(self.yaw_d)}

    def _read(self) -> None:
        c = self.world.client
        pos, q = p.getBasePositionAndOrientation(self.robot, physicsClientId=c)
        v, w = p.getBaseVelocity(self.robot, physicsClientId=c)
        self.p = np.array(pos)
        self.R = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)
        self.vel = np.array(v)
        self.w_body = self.R.T @ np.array(w)

    def _control(self, v_d: np.ndarray, r_d: float) -> np.ndarray:
        """Rotor thrusts (N) for the commanded velocity and yaw rate."""
        R = self.R
        acc = KV * (v_d - self.vel)
        na = float(np.linalg.norm(acc))
        if na > A_MAX:
            acc *= A_MAX / na
        F = MASS * (acc + np.array([0.0, 0.0, G]))
        fxy = math.hypot(F[0], F[1])
        lim = max(F[2], 0.1 * MASS * G) * math.tan(TILT_MAX)
        if fxy > lim:
            F[0] *= lim / fxy
            F[1] *= lim / fxy
        F[2] = max(F[2], 0.1 * MASS * G)
        b3d = F / np.linalg.norm(F)
        yaw = math.atan2(R[1, 0], R[0, 0])
        self.yaw_d = yaw + max(-0.5, min(0.5, _wrap(self.yaw_d + r_d * PHYS_DT - yaw)))
        b1c = np.array([math.cos(self.yaw_d), math.sin(self.yaw_d), 0.0])
        b2d = np.cross(b3d, b1c)
        b2d /= np.linalg.norm(b2d)
        Rd = np.column_stack([np.cross(b2d, b3d), b2d, b3d])
        E = Rd.T @ R - R.T @ Rd
        e_r = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
        w = self.w_body
        e_w = w - np.array([0.0, 0.0, r_d])
        tau = -K_R * e_r - K_W * e_w + np.cross(w, INERTIA * w)
        T = float(F @ R[:, 2])
        f = _ALLOC_INV @ np.array([T, tau[0], tau[1], tau[2]])
        return np.clip(f, 0.0, F_MAX)

    def _advance(self, a: np.ndarray) -> bool:
        c = self.world.client
        v_d = np.array([a[0] * VXY_MAX, a[1] * VXY_MAX, a[2] * VZ_MAX])
        r_d = float(a[3]) * YAW_RATE_MAX
        collided = False
        for _ in range(SUBSTEPS):
            f = self._control(v_d, r_d)
            self.thrusts = f
            for i in range(4):
                p.applyExternalForce(self.robot, -1, (0.0, 0.0, float(f[i])),
                                     (float(ROTOR_POS[i, 0]), float(ROTOR_POS[i, 1]), 0.0), p.LINK_FRAME,
                                     physicsClientId=c)
            tz = float(KM_OVER_KF * (ROTOR_SPIN @ f))
            p.applyExternalTorque(self.robot, -1, (self.R[:, 2] * tz).tolist(), p.WORLD_FRAME, physicsClientId=c)
            p.stepSimulation(physicsClientId=c)
            self._read()
            if self.world.in_contact(self.robot) or self.world.out_of_bounds(self.p):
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
        return np.concatenate([self._norm_pos(self.p), self.vel / (2 * VXY_MAX), self.R[:, 0], self.R[:, 1],
                               self.w_body / W_NORM]).astype(np.float32)
