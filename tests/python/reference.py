"""Independent reference implementation of the oscillatable-pack chassis.

Written from docs/model-spec.md (sections 3, 4 and 6) alone, in numpy/scipy, so that
the FMU can be checked against something that shares no code with it:

    P dx/dt = Q(vx) x + R(vx) delta,      x = [vy, r, r_b, psi_b]   (oscillatable chassis)
                                          x = [vy, r]               (fixed chassis)

Inputs (delta, vx) are held constant over a communication step, so the zero-order-hold
discretisation through the matrix exponential of the augmented matrix [[A, B], [0, 0]] h is
exact. Low speed (model-spec section 6, as made precise in the FMU contract): with
u = max(vx, vxLow), every tyre term of Q uses 1/u, the inertial terms keep the true vx and R is
scaled by vx/u, i.e. alpha_f = (vy + a r - vx delta)/u and alpha_r = (vy - b r)/u.

Output convention used everywhere here (and by an FMI co-simulation master): the outputs at a
communication point t_k are computed from the state x(t_k) and the inputs that hold at t_k. In a
loop "set inputs u_k, doStep, get outputs" the outputs read after the step ending at t_{k+1} are
therefore g(x_{k+1}, u_k), and those read right after initialisation are g(x_0, u_0).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import brentq, minimize_scalar

DEG = math.pi / 180.0

#: Names of the FMU's Real outputs, in the order `Outputs.as_array` uses.
REAL_OUTPUTS = (
    "yawRate",
    "packAngle",
    "packRate",
    "vy",
    "sideslip",
    "ay",
    "packMoment",
    "alphaFront",
    "alphaRear",
    "FyFront",
    "FyRear",
)


@dataclass(frozen=True)
class Params:
    """Model parameters in SI units; defaults are the paper's values (model-spec section 2)."""

    m: float = 1570.0  # total vehicle mass, pack included [kg]
    mb: float = 597.0  # pack mass [kg]
    Iz: float = 2230.0  # body + pack own yaw inertia about O [kg m2]
    Izb: float = 328.0  # pack yaw inertia about its own centre [kg m2]
    a: float = 1.25  # O to front axle [m]
    b: float = 1.31  # O to rear axle [m]
    Caf: float = 124896.0  # front axle cornering stiffness, positive [N/rad]
    Car: float = 197736.0  # rear axle cornering stiffness, positive [N/rad]
    Kb: float = 25.0 / DEG  # pack rotation stiffness, 25 N m/deg [N m/rad]
    Cb: float = 18.0 / DEG  # pack rotation damping, 18 N m s/deg [N m s/rad]
    lc: float = 1.28  # moment arm of the two spring-damper sets [m]
    e1: float = 0.0  # pivot Orb ahead of O [m]
    e2: float = 0.0  # pack centre of mass ahead of Orb [m]
    packStrokeMax: float = 8.0 * DEG  # design limit of |psi_b| [rad]
    packLocked: bool = False  # True: fixed (conventional) chassis
    vxLow: float = 0.5  # low-speed regularisation speed [m/s]

    def replace(self, **changes) -> "Params":
        return dataclasses.replace(self, **changes)

    def start_values(self) -> dict:
        """The parameters as FMU start values (name -> value)."""
        return dataclasses.asdict(self)

    # Calculated parameters (model-spec section 2).
    @property
    def l(self) -> float:
        return self.a + self.b

    @property
    def springStiffness(self) -> float:
        return self.Kb / (2.0 * self.lc**2)

    @property
    def damperCoefficient(self) -> float:
        return self.Cb / (2.0 * self.lc**2)

    @property
    def packDampingRatio(self) -> float:
        return self.Cb / (2.0 * math.sqrt(self.Kb * self.Izb))

    @property
    def packNaturalFrequency(self) -> float:
        return math.sqrt(self.Kb / self.Izb) / (2.0 * math.pi)

    @property
    def understeerGradient(self) -> float:
        return self.m / self.l**2 * (self.b / self.Caf - self.a / self.Car)

    @property
    def n_states(self) -> int:
        return 2 if self.packLocked else 4


CALCULATED_PARAMETERS = (
    "l",
    "springStiffness",
    "damperCoefficient",
    "packDampingRatio",
    "packNaturalFrequency",
    "understeerGradient",
)


def regularised_speed(p: Params, vx: float) -> float:
    """u = max(vx, vxLow): the speed the tyre terms divide by."""
    return max(vx, p.vxLow)


def matrix_p(p: Params) -> np.ndarray:
    e, e2 = p.e1 + p.e2, p.e2
    full = np.array(
        [
            [p.m, p.mb * e, p.mb * e2, 0.0],
            [p.mb * e, p.Iz + p.mb * e**2, p.Izb + p.mb * e * e2, 0.0],
            [p.mb * e2, p.Izb + p.mb * e * e2, p.Izb + p.mb * e2**2, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    n = p.n_states
    return full[:n, :n]


def matrix_q(p: Params, vx: float) -> np.ndarray:
    e, e2 = p.e1 + p.e2, p.e2
    u = regularised_speed(p, vx)
    full = np.array(
        [
            [-(p.Caf + p.Car) / u, -(p.a * p.Caf - p.b * p.Car) / u - p.m * vx, 0.0, 0.0],
            [
                -(p.a * p.Caf - p.b * p.Car) / u,
                -(p.a**2 * p.Caf + p.b**2 * p.Car) / u - p.mb * e * vx,
                0.0,
                0.0,
            ],
            [0.0, -p.mb * e2 * vx, -p.Cb, -p.Kb],
            [0.0, 0.0, 1.0, 0.0],
        ]
    )
    n = p.n_states
    return full[:n, :n]


def matrix_r(p: Params, vx: float) -> np.ndarray:
    """R as a column (n x 1); scaled by vx/u so that alpha_f uses vx*delta/u."""
    scale = vx / regularised_speed(p, vx)
    full = np.array([[p.Caf], [p.a * p.Caf], [0.0], [0.0]]) * scale
    return full[: p.n_states, :]


def state_space(p: Params, vx: float) -> tuple[np.ndarray, np.ndarray]:
    """A = P^-1 Q, B = P^-1 R (B as an n x 1 column)."""
    pm = matrix_p(p)
    return np.linalg.solve(pm, matrix_q(p, vx)), np.linalg.solve(pm, matrix_r(p, vx))


def zoh_matrices(p: Params, vx: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold step: x(t+h) = Phi x(t) + Gamma delta, from expm([[A, B], [0, 0]] h)."""
    a, b = state_space(p, vx)
    n = a.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = a
    aug[:n, n:] = b
    e = scipy.linalg.expm(aug * h)
    return e[:n, :n], e[:n, n]


def full_state(p: Params, x: np.ndarray) -> np.ndarray:
    """[vy, r, r_b, psi_b] from either chassis' state (the locked pack has r_b = psi_b = 0)."""
    out = np.zeros(4)
    out[: x.shape[0]] = x
    return out


def outputs(p: Params, x: np.ndarray, delta: float, vx: float, ab=None) -> dict:
    """All outputs at one instant, from the state and the inputs that hold at that instant.
    `ab` optionally passes state_space(p, vx) already computed."""
    a, b = state_space(p, vx) if ab is None else ab
    dx = a @ x + b[:, 0] * delta
    vy, r, r_b, psi_b = full_state(p, x)
    u = regularised_speed(p, vx)
    alpha_f = (vy + p.a * r - vx * delta) / u
    alpha_r = (vy - p.b * r) / u
    return {
        "yawRate": r,
        "packAngle": psi_b,
        "packRate": r_b,
        "vy": vy,
        "sideslip": math.atan2(vy, u),
        "ay": dx[0] + vx * r,
        "packMoment": 0.0 if p.packLocked else p.Kb * psi_b + p.Cb * r_b,
        "alphaFront": alpha_f,
        "alphaRear": alpha_r,
        "FyFront": -p.Caf * alpha_f,
        "FyRear": -p.Car * alpha_r,
        "packStrokeExceeded": abs(psi_b) > p.packStrokeMax,
    }


class ZohStepper:
    """Steps the reference with held inputs, caching Phi/Gamma per (vx, h)."""

    def __init__(self, p: Params):
        self.p = p
        self.x = np.zeros(p.n_states)
        self._cache: dict = {}

    def set_params(self, p: Params) -> None:
        """Change (tunable) parameters between steps; the state is kept."""
        if p.packLocked != self.p.packLocked:
            raise ValueError("packLocked cannot change during a run")
        self.p = p
        self._cache.clear()

    def _cached(self, key, compute):
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    def step(self, delta: float, vx: float, h: float) -> None:
        phi, gamma = self._cached((vx, h), lambda: zoh_matrices(self.p, vx, h))
        self.x = phi @ self.x + gamma * delta

    def outputs(self, delta: float, vx: float) -> dict:
        ab = self._cached(vx, lambda: state_space(self.p, vx))
        return outputs(self.p, self.x, delta, vx, ab)


def simulate(p: Params, times: np.ndarray, delta: np.ndarray, vx: np.ndarray) -> dict:
    """Run from rest on the grid `times` (t_0..t_n) with delta[k], vx[k] held on [t_k, t_k+1).

    delta and vx have one value per step (n values; a value for t_n is ignored if given).
    Returns {output name: array of n+1 values at t_0..t_n} with the co-simulation convention of
    the module docstring: y_0 = g(x_0, u_0), y_{k+1} = g(x_{k+1}, u_k).
    """
    times = np.asarray(times, dtype=float)
    n = times.size - 1
    delta, vx = (np.broadcast_to(np.asarray(v, dtype=float), (n,)) if np.ndim(v) == 0
                 else np.asarray(v, dtype=float)[:n] for v in (delta, vx))
    stepper = ZohStepper(p)
    rows = [stepper.outputs(delta[0], vx[0])]
    for k in range(n):
        stepper.step(delta[k], vx[k], times[k + 1] - times[k])
        rows.append(stepper.outputs(delta[k], vx[k]))
    return {name: np.array([row[name] for row in rows]) for name in rows[0]}


def frequency_response(p: Params, vx: float, f_hz) -> np.ndarray:
    """Analytic r/delta = C (jw I - A)^-1 B at the frequencies f_hz [Hz] (complex, 1/s)."""
    a, b = state_space(p, vx)
    c = np.zeros(a.shape[0])
    c[1] = 1.0  # yaw rate is the second state
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    eye = np.eye(a.shape[0])
    h = np.array([c @ np.linalg.solve(2j * math.pi * fk * eye - a, b[:, 0]) for fk in f])
    return h if np.ndim(f_hz) else h[0]


def gain_db(h) -> np.ndarray:
    return 20.0 * np.log10(np.abs(h))


def phase_deg(h) -> np.ndarray:
    return np.degrees(np.angle(h))


def table5_indicators(p: Params, vx: float) -> dict:
    """The six indicators of paper Table 5 from the analytic frequency response."""
    def h(f):
        return frequency_response(p, vx, f)

    peak = minimize_scalar(lambda f: -gain_db(h(f)), bounds=(0.4, 2.0), method="bounded",
                           options={"xatol": 1e-6})
    return {
        "gain_0Hz_dB": gain_db(h(0.0)),
        "f_r_Hz": peak.x,
        "gain_fr_dB": -peak.fun,
        "phase_0.1Hz_deg": phase_deg(h(0.1)),
        "phase_1Hz_deg": phase_deg(h(1.0)),
        "f_45deg_Hz": brentq(lambda f: phase_deg(h(f)) + 45.0, 1.0, 4.0, xtol=1e-9),
    }
