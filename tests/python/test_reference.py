"""Checks of the reference model itself (no FMU): it must be right before it can judge the FMU.

Each check compares the reference with something derived another way: the force and moment
balances of model-spec section 3, the classical single-track model, an adaptive ODE solver,
the paper's numbers (Table 5, Section 4).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import reference
from cases import CONFIGURATIONS, SPEED_100, assert_signals_match, table5_deviations, manoeuvre

RNG = np.random.default_rng(20240611)


def random_state_and_input(p: reference.Params):
    return RNG.normal(size=p.n_states) * [0.5, 0.2, 0.3, 0.05][: p.n_states], float(RNG.normal(0, 0.05))


@pytest.mark.parametrize("name", list(CONFIGURATIONS))
def test_mass_matrix_is_symmetric_positive_definite(name):
    pm = reference.matrix_p(CONFIGURATIONS[name])
    np.testing.assert_array_equal(pm, pm.T)
    assert np.all(np.linalg.eigvalsh(pm) > 0)


def test_mass_matrix_is_the_kinetic_energy_of_body_and_pack():
    """P (rows vy, r, r_b) is the Hessian of the kinetic energy of the two rigid bodies at
    psi_b = 0: the body (mass m - mb at O, yaw inertia Iz - Izb) and the pack (mass mb at
    x = e1 + e2, lateral velocity vy + (e1 + e2) r + e2 r_b, yaw rate r + r_b, inertia Izb)."""
    p = CONFIGURATIONS["oscillatable-offsets"]
    e = p.e1 + p.e2

    def kinetic_energy(v):
        vy, r, r_b = v
        body = 0.5 * (p.m - p.mb) * vy**2 + 0.5 * (p.Iz - p.Izb) * r**2
        pack = 0.5 * p.mb * (vy + e * r + p.e2 * r_b) ** 2 + 0.5 * p.Izb * (r + r_b) ** 2
        return body + pack

    # The energy is quadratic: its Hessian from polarisation on the unit vectors is exact.
    unit = np.eye(3)
    hessian = np.array([[kinetic_energy(unit[i] + unit[j]) - kinetic_energy(unit[i]) - kinetic_energy(unit[j])
                         for j in range(3)] for i in range(3)])
    np.fill_diagonal(hessian, [2 * kinetic_energy(unit[i]) for i in range(3)])
    np.testing.assert_allclose(reference.matrix_p(p)[:3, :3], hessian, rtol=1e-12)


@pytest.mark.parametrize("name", ["oscillatable-offsets", "fixed-offsets"])
def test_steady_turn_with_offsets_balances_forces_and_moments(name):
    """In a steady turn (dx/dt = 0) the axle forces carry the centripetal force m vx r, their
    moment about O carries that of the pack's mass, mb e vx r (the whole vehicle's centre of
    mass is mb e / m ahead of O), and the pack spring holds the centripetal force of the pack
    acting e2 ahead of the pivot: Kb psi_b = -mb e2 vx r."""
    p = CONFIGURATIONS[name]
    vx, delta = 20.0, 0.02
    a_mat, b_mat = reference.state_space(p, vx)
    x = np.linalg.solve(a_mat, -b_mat[:, 0] * delta)
    out = reference.outputs(p, x, delta, vx)
    r = x[1]
    e = p.e1 + p.e2
    assert out["FyFront"] + out["FyRear"] == pytest.approx(p.m * vx * r, rel=1e-10)
    assert p.a * out["FyFront"] - p.b * out["FyRear"] == pytest.approx(p.mb * e * vx * r, rel=1e-9)
    if not p.packLocked:
        assert p.Kb * x[3] == pytest.approx(-p.mb * p.e2 * vx * r, rel=1e-10)
        assert x[2] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("vx", [5.0, SPEED_100, 40.0])
def test_design_point_satisfies_the_papers_balances(vx):
    """With e1 = e2 = 0 the equations are the paper's Eq. 21-22 (model-spec section 3):
    m (dvy/dt + vx r) = Fyf + Fyr;  Iz dr/dt + Izb dr_b/dt = a Fyf - b Fyr;
    Izb (dr/dt + dr_b/dt) + Cb r_b + Kb psi_b = 0;  dpsi_b/dt = r_b."""
    p = reference.Params()
    a_mat, b_mat = reference.state_space(p, vx)
    for _ in range(5):
        x, delta = random_state_and_input(p)
        vy, r, r_b, psi_b = x
        dvy, dr, drb, dpsib = a_mat @ x + b_mat[:, 0] * delta
        fyf = -p.Caf * ((vy + p.a * r) / vx - delta)
        fyr = -p.Car * ((vy - p.b * r) / vx)
        scale = p.Caf * 0.1
        assert p.m * (dvy + vx * r) == pytest.approx(fyf + fyr, abs=1e-9 * scale)
        assert p.Iz * dr + p.Izb * drb == pytest.approx(p.a * fyf - p.b * fyr, abs=1e-9 * scale)
        assert p.Izb * (dr + drb) + p.Cb * r_b + p.Kb * psi_b == pytest.approx(0.0, abs=1e-9 * scale)
        assert dpsib == pytest.approx(r_b, rel=1e-12)


def test_fixed_chassis_is_the_classical_single_track_model():
    """The fixed chassis with e = 0 is the bicycle model with mass m and inertia Iz, written
    here in its textbook form."""
    p = reference.Params(packLocked=True)
    vx = SPEED_100
    a_mat, b_mat = reference.state_space(p, vx)
    cf, cr, a, b, m, iz = p.Caf, p.Car, p.a, p.b, p.m, p.Iz
    a_book = np.array([[-(cf + cr) / (m * vx), (b * cr - a * cf) / (m * vx) - vx],
                       [(b * cr - a * cf) / (iz * vx), -(a * a * cf + b * b * cr) / (iz * vx)]])
    b_book = np.array([cf / m, a * cf / iz])
    np.testing.assert_allclose(a_mat, a_book, rtol=1e-13)
    np.testing.assert_allclose(b_mat[:, 0], b_book, rtol=1e-13)


@pytest.mark.parametrize("locked", [False, True])
def test_steady_state_yaw_gain_is_the_understeer_formula(locked):
    """r/delta at 0 Hz = vx / (l (1 + K_us vx^2)) for both chassis (the pack does not move in a
    steady turn: its spring carries no moment once r is constant)."""
    p = reference.Params(packLocked=locked)
    vx = SPEED_100
    expected = vx / (p.l * (1.0 + p.understeerGradient * vx**2))
    assert reference.frequency_response(p, vx, 0.0).real == pytest.approx(expected, rel=1e-12)


def test_derived_parameters_match_the_paper():
    """Paper Section 4: kb = 437.13 N/m, cb = 314.74 N s/m, pack damping ratio 0.75."""
    p = reference.Params()
    assert p.springStiffness == pytest.approx(437.13, abs=0.005)
    assert p.damperCoefficient == pytest.approx(314.74, abs=0.005)
    assert p.packDampingRatio == pytest.approx(0.75, abs=0.005)
    assert p.l == pytest.approx(2.56)
    assert p.packNaturalFrequency == pytest.approx(math.sqrt(1432.394 / 328) / (2 * math.pi), rel=1e-6)


@pytest.mark.parametrize("name", list(CONFIGURATIONS))
def test_zero_order_hold_stepping_agrees_with_an_adaptive_ode_solver(name):
    """expm stepping vs solve_ivp (rtol 1e-12) over a manoeuvre with steer steps, sines and a
    speed ramp, integrating each held-input interval separately."""
    p = CONFIGURATIONS[name]
    h = 0.05
    delta, vx = manoeuvre(h, 7.0)
    times = np.arange(delta.size + 1) * h
    expected = reference.simulate(p, times, delta, vx)

    x = np.zeros(p.n_states)
    states = [x]
    for k in range(delta.size):
        a_mat, b_mat = reference.state_space(p, vx[k])
        sol = solve_ivp(lambda _t, y: a_mat @ y + b_mat[:, 0] * delta[k], (0.0, h), x,
                        method="DOP853", rtol=1e-12, atol=1e-15)
        x = sol.y[:, -1]
        states.append(x)
    integrated = {"yawRate": [s[1] for s in states], "vy": [s[0] for s in states]}
    if not p.packLocked:
        integrated |= {"packRate": [s[2] for s in states], "packAngle": [s[3] for s in states]}
    assert_signals_match(integrated, expected, rtol=1e-9, names=integrated, context=name)


def test_outputs_follow_their_definitions():
    """Sideslip, ay, pack moment, slip angles and forces from model-spec section 4."""
    p = reference.Params()
    x, delta = random_state_and_input(p)
    vx = SPEED_100
    out = reference.outputs(p, x, delta, vx)
    vy, r, r_b, psi_b = x
    dvy = (reference.state_space(p, vx)[0] @ x + reference.state_space(p, vx)[1][:, 0] * delta)[0]
    assert out["sideslip"] == math.atan2(vy, vx)
    assert out["ay"] == pytest.approx(dvy + vx * r, rel=1e-12)
    assert out["packMoment"] == pytest.approx(p.Kb * psi_b + p.Cb * r_b, rel=1e-12)
    assert out["alphaFront"] == pytest.approx((vy + p.a * r) / vx - delta, rel=1e-12)
    assert out["alphaRear"] == pytest.approx((vy - p.b * r) / vx, rel=1e-12)
    # ay is also the total lateral force over the mass (lateral balance, e = 0)
    assert out["ay"] == pytest.approx((out["FyFront"] + out["FyRear"]) / p.m, rel=1e-10)


# Low speed (FMU contract, model-spec section 6) ----------------------------------------------

def test_low_speed_regularisation_is_invisible_above_vx_low():
    p = reference.Params()
    vx = 3.0 * p.vxLow
    a_mat, b_mat = reference.state_space(p, vx)
    # The unregularised equations, written out for vx > vxLow.
    pm = reference.matrix_p(p)
    q_vx = reference.matrix_q(p.replace(vxLow=0.0), vx)
    np.testing.assert_allclose(a_mat, np.linalg.solve(pm, q_vx), rtol=1e-14)
    np.testing.assert_allclose(b_mat, np.linalg.solve(pm, reference.matrix_r(p.replace(vxLow=0.0), vx)), rtol=1e-14)


def test_standstill_steering_has_no_effect_and_motion_decays():
    for locked in (False, True):
        p = reference.Params(packLocked=locked)
        a_mat, b_mat = reference.state_space(p, 0.0)
        np.testing.assert_array_equal(b_mat, 0.0)
        assert np.all(np.linalg.eigvals(a_mat).real < 0)


def test_outputs_are_continuous_across_vx_low():
    p = reference.Params()
    x, delta = random_state_and_input(p)
    below = reference.outputs(p, x, delta, p.vxLow * (1 - 1e-9))
    above = reference.outputs(p, x, delta, p.vxLow * (1 + 1e-9))
    for name in reference.REAL_OUTPUTS:
        assert below[name] == pytest.approx(above[name], rel=1e-6, abs=1e-6), name


# Paper Table 5 from the analytic frequency response ------------------------------------------

@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_analytic_response_reproduces_paper_table5(chassis):
    measured = reference.table5_indicators(CONFIGURATIONS[chassis], SPEED_100)
    off = table5_deviations(measured, chassis)
    assert not off, f"{chassis}: (reference, paper) outside the spec's tolerance: {off}"


def test_analytic_response_gives_the_specs_sharper_values():
    """Model-spec section 5: the linear model gives f_r = 1.085 Hz (oscillatable) and -22.44 deg
    at 1 Hz (fixed)."""
    assert reference.table5_indicators(CONFIGURATIONS["oscillatable"], SPEED_100)["f_r_Hz"] == pytest.approx(1.085, abs=5e-4)
    assert reference.table5_indicators(CONFIGURATIONS["fixed"], SPEED_100)["phase_1Hz_deg"] == pytest.approx(-22.44, abs=5e-3)
