"""The paper's law 1 (eq. control_velocity, with the errata's corrections) written again in
Python, from the equations: what a researcher's own law looks like. Registered as
"python-velocity", it drives the same scenes as the C++ law "velocity".

    import flotilla, law1
    law1.register()
    flotilla.Scene.load("scenes/paper_four_usv.xml").run(law="python-velocity")
"""
import math

import numpy as np

import flotilla


def _sgn(x, eps):
    if eps > 0:
        return max(-1.0, min(1.0, x / eps))
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


class VelocityLaw(flotilla.Law):
    """s = R^T [h' + k_P F_i(h) + k_I theta], theta' = F_i(h),
    R^T h'' = -k s - gamma sgn(s) - R^T [k_P F_i(h') + k_I F_i(h)]."""

    state_size = 2
    needs_relative_velocity = True

    def __init__(self, context):
        super().__init__(context)
        g = context.gains
        self.k, self.k_P, self.k_I, self.gamma = g["k"], g["k_P"], g["k_I"], g["gamma"]
        p = context.hull
        if any(p[name] != 0 for name in ("d11_u", "d11_uu", "d22_v", "d22_r", "d23_v", "d23_r", "d32_v", "d32_r",
                                         "d33_v", "d33_r")):
            raise ValueError("this example models linear damping only")
        self.p = p
        M = np.array([[p["m11"], 0, 0], [0, p["m22"], p["m23"]], [0, p["m23"], p["m33"]]])
        self.D = np.array([[p["d11"], 0, 0], [0, p["d22"], p["d23"]], [0, p["d32"], p["d33"]]])
        self.M_inverse = np.linalg.inv(M)
        det = p["m22"] * p["m33"] - p["m23"] * p["m23"]
        self.b_u = 1.0 / p["m11"]
        self.b_lateral = -p["m23"] / det + p["m22"] / det * p["l"]  # b_v + b_r l (errata 3)
        self.eps = context.boundary_layer

    def initial_state(self, start):
        return start["theta0"]

    def drift(self, u, v, r):
        """The hand point's body-frame acceleration without input or disturbance (errata 2)."""
        p = self.p
        nu = np.array([u, v, r])
        coriolis = np.array([-p["m22"] * v * r - p["m23"] * r * r, p["m11"] * u * r,
                             (p["m22"] - p["m11"]) * u * v + p["m23"] * u * r])
        g = -self.M_inverse @ (coriolis + self.D @ nu)
        return g[0] - r * v - r * r * p["l"], g[1] + p["l"] * g[2] + r * u

    def compute(self, obs, state):
        c, s = obs.cos_psi, obs.sin_psi
        lateral = obs.v + obs.r * self.p["l"]
        hv = (c * obs.u - s * lateral, s * obs.u + c * lateral)
        gh = self.context.gradient(obs.relative_position)
        gv = self.context.gradient(obs.relative_velocity)
        w = (hv[0] + self.k_P * gh[0] + self.k_I * state[0], hv[1] + self.k_P * gh[1] + self.k_I * state[1])
        sliding = (c * w[0] + s * w[1], -s * w[0] + c * w[1])
        f = (self.k_P * gv[0] + self.k_I * gh[0], self.k_P * gv[1] + self.k_I * gh[1])
        a = (-self.k * sliding[0] - self.gamma * _sgn(sliding[0], self.eps) - (c * f[0] + s * f[1]),
             -self.k * sliding[1] - self.gamma * _sgn(sliding[1], self.eps) - (-s * f[0] + c * f[1]))
        drift = self.drift(obs.u, obs.v, obs.r)
        F = (a[0] - drift[0]) / self.b_u
        T = (a[1] - drift[1]) / self.b_lateral
        return F, T, (gh[0], gh[1])

    def switching_gain(self, state):
        return self.gamma


def register(name="python-velocity"):
    """Registers the law (once per process) under `name`, with law 1's gains."""
    if name not in flotilla.law_names():
        flotilla.register_law(name, VelocityLaw, gains=["k", "k_P", "k_I", "gamma"], defaults=[3, 1.5, 0.15, 2],
                              check=lambda g: next((f"{k} = {x} must be > 0" for k, x in g.items()
                                                    if not x > 0 and not (k == "gamma" and x == 0)), None),
                              summary="law 1 in Python (examples/python/law1.py)")
    return name
