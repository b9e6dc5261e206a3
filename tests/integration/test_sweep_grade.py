"""A sweep on a grade starts every variant in the steady motion of that grade.

Guards against the batch steady states leaving out the constant forcing of the
equations (dx/dt = A x + B T_e + c, with c the grade force): on a 3 % grade the
variants then started off equilibrium, decelerated before the tip-in, and their
peak and peak-to-peak acceleration were 4-10 % off the single run's.
"""

import numpy as np
from numpy.testing import assert_allclose

from drivetrain.models import build_model
from drivetrain.models.batch import BatchModel
from drivetrain.simulation import TipIn, simulate
from drivetrain.sweep import make_design, parse_vary, run_sweep

GRADE = {"vehicle.grade": 0.03}


def test_batch_steady_states_balance_the_grade():
    model = build_model("clutch-driveshaft", overrides=GRADE)
    batch = BatchModel(model)
    stiffness = np.array([400.0, 500.0, 900.0])
    P = batch.parameter_matrix({"clutch.stiffness": stiffness})
    X, te = batch.steady_states(P, 8.0)
    for k, value in enumerate(stiffness):
        one = build_model("clutch-driveshaft",
                          overrides={**GRADE, "clutch.stiffness": value}).steady_state(8.0)
        assert_allclose(te[k], one.engine_torque, rtol=1e-10)
        assert_allclose(X[k], [one.states[s] for s in model.state_names], rtol=1e-10,
                        atol=1e-12)
    # the grade's share of the steady torque: m g sin(grade) r_W / (n_g n_f)
    flat = build_model("clutch-driveshaft").steady_state(8.0).engine_torque
    v = model.vehicle
    assert_allclose(te[0] - flat, v.vehicle.grade_force * v.wheel.radius
                    / (v.gear_ratio(1) * v.final_drive.ratio), rtol=1e-9)


def test_a_sweep_on_a_grade_is_the_single_runs():
    design = make_design([parse_vary("clutch.stiffness=500,700")], "list")
    result = run_sweep(design, overrides=GRADE, t_end=3.0, rtol=1e-8)
    for k, value in enumerate([500.0, 700.0]):
        model = build_model("clutch-driveshaft", overrides={**GRADE, "clutch.stiffness": value})
        run = simulate(model, TipIn(), t_end=3.0)
        acc = run.outputs["vehicle_acceleration"]
        assert_allclose(result.column("peak_acceleration")[k], acc.max(), rtol=1e-4)
        # at rest in steady motion before the tip-in
        assert abs(result.column("min_acceleration")[k]) < 1e-6
