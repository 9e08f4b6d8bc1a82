"""The top view of the task as an RGB array (numpy only): the table seen from above (x to the
right, y forward, "north" up), the cup and its handle where the plant's parameters put them,
the upper arm, the forearm and the hand (wrist to the ring-finger tip, the plant's
``fingertip_x/y`` outputs), the shoulder at the origin.

The arm's kinematics follow design.md 2: shoulder angle 0 along +x, both joints
counter-clockwise seen from above; with ``mirror`` (a left arm) shoulder 0 along -x and both
clockwise. The elbow is at ``upper_arm_length`` along the upper arm, the wrist at
``forearm_length`` along the forearm (the plant's parameters; 0.15 m and 0.13 m by default).
"""

from __future__ import annotations

import math

import numpy as np

# The window, m: x in [-HALF, HALF], y in [Y0, Y0 + 2 HALF].
HALF = 0.42
Y0 = -0.30

TABLE = (236, 232, 222)
CUP = (150, 105, 70)
HANDLE = (230, 140, 30)
HANDLE_TOUCHED = (40, 170, 60)
ARM = (40, 80, 170)
FOREARM = (70, 120, 210)
HAND = (120, 160, 230)
JOINT = (20, 20, 20)
TIP = (210, 30, 30)
EP = (150, 150, 150)


def _grid(n):
    px = (np.arange(n) + 0.5) / n
    x = -HALF + px * 2 * HALF
    y = Y0 + 2 * HALF - px * 2 * HALF  # row 0 at the top (north)
    return np.meshgrid(x, y)


def _disc(img, X, Y, c, r, color):
    img[(X - c[0]) ** 2 + (Y - c[1]) ** 2 <= r * r] = color


def _ring(img, X, Y, c, r, w, color):
    d = np.sqrt((X - c[0]) ** 2 + (Y - c[1]) ** 2)
    img[np.abs(d - r) <= w / 2] = color


def _segment(img, X, Y, a, b, w, color):
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    L2 = dx * dx + dy * dy
    t = np.zeros_like(X) if L2 == 0 else np.clip(((X - ax) * dx + (Y - ay) * dy) / L2, 0.0, 1.0)
    px, py = ax + t * dx, ay + t * dy
    img[(X - px) ** 2 + (Y - py) ** 2 <= (w / 2) ** 2] = color


def arm_points(shoulder, elbow, upper, fore, mirror):
    """Shoulder, elbow and wrist positions (m) of the planar arm."""
    sx = -1.0 if mirror else 1.0
    el = (sx * upper * math.cos(shoulder), upper * math.sin(shoulder))
    wr = (el[0] + sx * fore * math.cos(shoulder + elbow), el[1] + fore * math.sin(shoulder + elbow))
    return (0.0, 0.0), el, wr


def top_view(env, size: int = 256) -> np.ndarray:
    X, Y = _grid(size)
    img = np.empty((size, size, 3), dtype=np.uint8)
    img[:] = TABLE
    p = env.plant_parameter
    cup = (p("cup_x", 0.0), p("cup_y", 0.3))
    cup_r = p("cup_radius", 0.04)
    h_r = p("handle_radius", 0.02)
    h_a = p("handle_angle", 0.0)
    mirror = bool(p("mirror", False))
    upper = p("upper_arm_length", 0.15)
    fore = p("forearm_length", 0.13)
    px = 2 * HALF / size
    _disc(img, X, Y, cup, cup_r, CUP)
    handle = (cup[0] + cup_r * math.cos(h_a), cup[1] + cup_r * math.sin(h_a))
    touched = env._flags is not None and env._flags[0]
    _ring(img, X, Y, handle, h_r, max(2.5 * px, 0.25 * h_r), HANDLE_TOUCHED if touched else HANDLE)
    if env._out is not None:
        o = env._out
        if np.all(np.isfinite(env.ep)):
            # the EP the arm was last sent to, as a faint arm
            s0, e0, w0 = arm_points(env.ep[0], env.ep[1], upper, fore, mirror)
            _segment(img, X, Y, s0, e0, 0.006, EP)
            _segment(img, X, Y, e0, w0, 0.005, EP)
        sh, el, wr = arm_points(o[0], o[1], upper, fore, mirror)
        tip = (o[6], o[7])
        _segment(img, X, Y, sh, el, 0.04, ARM)
        _segment(img, X, Y, el, wr, 0.03, FOREARM)
        _segment(img, X, Y, wr, tip, 0.022, HAND)
        _disc(img, X, Y, sh, 0.012, JOINT)
        _disc(img, X, Y, el, 0.010, JOINT)
        _disc(img, X, Y, wr, 0.008, JOINT)
        _disc(img, X, Y, tip, max(0.007, 2 * px), TIP)
    return img
