"""Exact discretisation: first- and zero-order hold against an ODE solution."""

import numpy as np
from panhard_ros.physics.discretize import discretize
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import full_inputs, RollPlaneModel
from panhard_ros.physics.stepping import Stepper
import pytest
from scipy.integrate import solve_ivp

MODEL = RollPlaneModel(VehicleParameters(sprung_cg_lateral_offset_m=0.02))


def run(discrete, u, x0):
    stepper = Stepper(discrete, x0, u[0])
    return np.array([x0] + [stepper.step(row).copy() for row in u[1:]])


def inputs(t):
    return full_inputs(np.column_stack([0.01 * np.sin(7 * t), 0.01 * np.cos(3 * t),
                                        0.07 * np.cos(7 * t), -0.03 * np.sin(3 * t),
                                        2.5 * np.sin(4 * t)]))


@pytest.mark.parametrize('hold', ['foh', 'zoh'])
def test_hold_matches_ode_with_the_same_input_interpolation(hold):
    dt = 0.01   # coarse on purpose: exactness does not depend on the step
    t = np.arange(0, 3, dt)
    u = inputs(t)
    x0 = MODEL.static_state()
    x = run(discretize(MODEL.a, MODEL.b, MODEL.b0, dt, hold), u, x0)

    def held(tau):
        k = min(int(tau / dt + 1e-12), len(t) - 2)
        if hold == 'zoh':
            return u[k]
        w = (tau - t[k]) / dt
        return (1 - w) * u[k] + w * u[k + 1]

    sol = solve_ivp(lambda tau, s: MODEL.a @ s + MODEL.b @ held(tau) + MODEL.b0, (0, t[-1]), x0,
                    t_eval=t, rtol=1e-11, atol=1e-14, max_step=dt / 4)
    scale = np.abs(sol.y).max(axis=1, keepdims=True)
    assert np.max(np.abs(sol.y - x.T) / scale) < 1e-6


def test_static_state_is_a_fixed_point():
    d = discretize(MODEL.a, MODEL.b, MODEL.b0, 1e-3)
    x0 = MODEL.static_state([0.01, -0.02, 0, 0, 1.0])
    u = full_inputs([0.01, -0.02, 0, 0, 1.0])
    x1 = d.ad @ x0 + d.b_current @ u + d.b_next @ u + d.constant
    np.testing.assert_allclose(x1, x0, atol=1e-14, rtol=1e-10)


def test_invalid_arguments():
    with pytest.raises(ValueError, match="hold = 'cubic'"):
        discretize(MODEL.a, MODEL.b, MODEL.b0, 1e-3, 'cubic')
    with pytest.raises(ValueError, match='dt_s = 0'):
        discretize(MODEL.a, MODEL.b, MODEL.b0, 0.0)
