"""PyArmPlant: a substitute plant written with pythonfmu (another tool than this project's
Rust export layer), with ArmPlant's contract variables (docs/design.md, "The interface contract").

It is deliberately a different, simpler model: each joint is an independent PD-driven inertia
I q'' = kp (EP - q) - kd q' (no coupling), integrated by backward Euler at the communication
step; the fingertip is the forward kinematics of the straight hand; a touch is a distance test
of the fingertip (handle) and of the forearm + hand segment (cup) in the table plane; the gaze
looks at the cup's centre from the start. Build it with

    pythonfmu build -f examples/python-plant/PyArmPlant.py -d OUT_DIR

and train on it with `reach train --plant OUT_DIR/PyArmPlant.fmu` (tests/python/test_crossval_pythonfmu.py).
"""

import math

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

SHOULDER_MAX = math.pi
ELBOW_MAX = math.radians(160.0)
HAND_LENGTH = 0.145  # wrist centre to fingertips, m (ArmPlant's hand)
RING_OFFSET = -0.0075  # ring finger's lateral offset, m
EYE = (0.0, 0.10, 0.25)


class PyArmPlant(Fmi2Slave):
    author = "reach-fmi"
    description = "Two decoupled PD joints (backward Euler), FK fingertip, distance-test touches: a pythonfmu substitute for ArmPlant"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # inputs
        self.ep_shoulder = math.pi / 2
        self.ep_elbow = math.pi / 2
        # parameters (same names, defaults and units as ArmPlant)
        self.shoulder_start = math.pi / 2
        self.elbow_start = math.pi / 2
        self.kp = 800.0
        self.kd = 40.0
        self.upper_arm_length = 0.15
        self.forearm_length = 0.13
        self.cup_x = 0.0
        self.cup_y = 0.30
        self.cup_radius = 0.04
        self.handle_radius = 0.02
        self.shoulder_inertia = 0.046  # kg m^2: the whole arm about the shoulder, elbow at 90 deg
        self.elbow_inertia = 0.0078  # kg m^2: forearm + hand about the elbow
        # outputs
        self.shoulder = self.shoulder_start
        self.elbow = self.elbow_start
        self.shoulder_velocity = 0.0
        self.elbow_velocity = 0.0
        self.gaze_pan = 0.0
        self.gaze_tilt = 0.0
        self.fingertip_x = 0.0
        self.fingertip_y = 0.0
        self.fingertip_z = 0.0
        self.handle_contact = False
        self.cup_contact = False
        self.reward = 0.0

        inp = dict(causality=Fmi2Causality.input, variability=Fmi2Variability.continuous)
        par = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        out = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.continuous)
        dis = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        self.register_variable(Real("ep_shoulder", description="Equilibrium point of the shoulder muscle, rad", **inp))
        self.register_variable(Real("ep_elbow", description="Equilibrium point of the elbow muscle, rad", **inp))
        for n, d in [
            ("shoulder", "Shoulder joint angle, rad"),
            ("elbow", "Elbow joint angle, rad"),
            ("shoulder_velocity", "Shoulder angular velocity, rad/s"),
            ("elbow_velocity", "Elbow angular velocity, rad/s"),
            ("gaze_pan", "Eye pan, rad"),
            ("gaze_tilt", "Eye tilt, rad"),
            ("fingertip_x", "Fingertip, world x, m"),
            ("fingertip_y", "Fingertip, world y, m"),
            ("fingertip_z", "Fingertip, world z, m"),
        ]:
            self.register_variable(Real(n, description=d, **out))
        self.register_variable(Boolean("handle_contact", description="The fingertip touched the handle during the last step", **dis))
        self.register_variable(Boolean("cup_contact", description="The forearm or hand touched the cup during the last step", **dis))
        self.register_variable(Real("reward", description="1 when handle_contact, else 0", **dis))
        for n in ["shoulder_start", "elbow_start", "kp", "kd", "upper_arm_length", "forearm_length", "cup_x", "cup_y",
                  "cup_radius", "handle_radius", "shoulder_inertia", "elbow_inertia"]:
            self.register_variable(Real(n, **par))

    # --- model -----------------------------------------------------------------------------
    def _outputs(self):
        s, e = self.shoulder, self.elbow
        ex, ey = self.upper_arm_length * math.cos(s), self.upper_arm_length * math.sin(s)
        ux, uy = math.cos(s + e), math.sin(s + e)
        r = self.forearm_length + HAND_LENGTH
        self.fingertip_x = ex + r * ux - RING_OFFSET * uy
        self.fingertip_y = ey + r * uy + RING_OFFSET * ux
        self.fingertip_z = 0.0
        hx, hy = self.cup_x + self.cup_radius, self.cup_y
        handle = math.hypot(self.fingertip_x - hx, self.fingertip_y - hy) < self.handle_radius + 0.007
        # distance from the cup axis to the segment elbow -> fingertip
        px, py = self.cup_x - ex, self.cup_y - ey
        t = max(0.0, min(r, px * ux + py * uy))
        cup = math.hypot(px - t * ux, py - t * uy) < self.cup_radius + 0.015
        return handle, cup

    def _look_at_cup(self):
        dx, dy, dz = self.cup_x - EYE[0], self.cup_y - EYE[1], 0.03 - EYE[2]
        self.gaze_pan = math.atan2(-dx, dy)
        self.gaze_tilt = math.atan2(dz, math.hypot(dx, dy))

    def exit_initialization_mode(self):
        self.shoulder, self.elbow = self.shoulder_start, self.elbow_start
        self.shoulder_velocity = self.elbow_velocity = 0.0
        self._look_at_cup()
        self.handle_contact, self.cup_contact = self._outputs()
        self.reward = 1.0 if self.handle_contact else 0.0

    def do_step(self, current_time, step_size):
        h = step_size
        eps = min(max(self.ep_shoulder, 0.0), SHOULDER_MAX)
        epe = min(max(self.ep_elbow, 0.0), ELBOW_MAX)
        for q, v, ep, inertia in [("shoulder", "shoulder_velocity", eps, self.shoulder_inertia),
                                  ("elbow", "elbow_velocity", epe, self.elbow_inertia)]:
            x, w = getattr(self, q), getattr(self, v)
            # backward Euler of I x'' = kp (ep - x) - kd x'
            w = (w + h / inertia * self.kp * (ep - x)) / (1.0 + h * self.kd / inertia + h * h * self.kp / inertia)
            setattr(self, v, w)
            setattr(self, q, x + h * w)
        self.handle_contact, self.cup_contact = self._outputs()
        self.reward = 1.0 if self.handle_contact else 0.0
        return True
