"""A model's regimes (nonlinear.regimes): steady states in the right regime, state mapping."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.components.clutch_friction import ClutchFrictionParameters, ClutchPhase
from drivetrain.errors import ModelError, ParameterError
from drivetrain.models import build_model
from drivetrain.nonlinear import BacklashParameters, DamperSpringParameters

B = 0.05
GRADE = {"vehicle.grade": -0.03}  # downhill: the driveshaft carries an overrun torque


@pytest.fixture(scope="module")
def lash_level():
    return build_model("clutch-driveshaft", lash={"driveshaft": B})


@pytest.fixture(scope="module")
def lash_downhill():
    return build_model("clutch-driveshaft", overrides=GRADE, lash={"driveshaft": B})


@pytest.fixture(scope="module")
def clutch():
    return build_model(
        "clutch-driveshaft", clutch_friction=ClutchFrictionParameters(disc_inertia=0.02)
    )


@pytest.mark.parametrize(("fixture", "overrides", "side"), [
    ("lash_level", None, +1),
    ("lash_downhill", GRADE, -1),
])
def test_steady_lash_rests_on_the_flank_that_carries_the_torque(request, fixture, overrides, side):
    model = request.getfixturevalue(fixture)
    ss = model.steady_state(5.0)
    linear = build_model("clutch-driveshaft", overrides=overrides).steady_state(5.0)
    torque = linear.outputs["driveshaft_torque"]  # the same torque, any compliance
    assert np.sign(torque) == side
    q = ss.states["q_driveshaft_lash.spring"]
    assert_allclose(q, side * B / 2 + torque / 10000.0, rtol=1e-9)  # k_S, Table 6.1
    assert_allclose(ss.engine_torque, linear.engine_torque, rtol=1e-9)
    label = "positive_contact" if side > 0 else "negative_contact"
    assert model.regimes.steady_regimes(5.0) == {"driveshaft_lash": label}


def test_lock_up_conserves_angular_momentum(clutch):
    slipping = clutch.regimes.compiled(ClutchPhase.SLIPPING)
    x = np.array([0.30 * 200.0, 0.02 * 150.0, 0.01, 30.0, 0.002, 1000.0])
    xl = clutch.regimes.map_state(x, ClutchPhase.SLIPPING, ClutchPhase.LOCKED)
    names = clutch.regimes.compiled(ClutchPhase.LOCKED).state_names
    # engine 200 rad/s and disc 150 rad/s joined: p = I_e w_e + I_f w_d on I_e + I_f
    assert_allclose(xl[names.index("p_engine.inertia")], 0.30 * 200 + 0.02 * 150, rtol=1e-12)
    for name in ("q_clutch.spring", "q_driveshaft.spring", "p_vehicle.mass"):
        assert_allclose(xl[names.index(name)], x[slipping.state_names.index(name)], rtol=1e-12)


def test_release_gives_each_side_its_momentum_at_the_common_speed(clutch):
    locked = clutch.regimes.compiled(ClutchPhase.LOCKED)
    x = np.array([0.32 * 180.0, 0.01, 30.0, 0.002, 1000.0])
    xs = clutch.regimes.map_state(x, ClutchPhase.LOCKED, ClutchPhase.SLIPPING)
    names = clutch.regimes.compiled(ClutchPhase.SLIPPING).state_names
    assert_allclose(xs[names.index("p_engine.inertia")], 0.30 * 180.0, rtol=1e-12)
    assert_allclose(xs[names.index("p_clutch_friction.disc_inertia")], 0.02 * 180.0, rtol=1e-12)
    # and back again: nothing is lost when the speeds are equal
    back = clutch.regimes.map_state(xs, ClutchPhase.SLIPPING, ClutchPhase.LOCKED)
    assert_allclose(back, x, rtol=1e-12)
    e_locked = locked.stored(x)
    e_slip = clutch.regimes.compiled(ClutchPhase.SLIPPING).stored(xs)
    assert_allclose(e_slip, e_locked, rtol=1e-12)


def test_phase_systems_generate_no_jacobian(clutch, lash_level):
    """Guards against generating a Jacobian for the clutch phases again: the runs
    never evaluate it (scipy's methods take their own difference quotients as fast),
    and deriving it was most of the phases' generation time."""
    for model in (clutch, lash_level):
        for phase in model.regimes.phases:
            module = model.regimes.compiled(phase).module
            assert hasattr(module, "_rhs")
            assert not hasattr(module, "_jac") and not hasattr(module, "_tgrad")


def test_standstill_state_has_only_the_engine_turning(clutch):
    x = clutch.regimes.standstill_state(80.0)
    c = clutch.regimes.compiled(ClutchPhase.SLIPPING)
    names, _, rows = c.flow_matrix
    flows = dict(zip(names, rows @ x, strict=True))
    assert_allclose(flows["engine.inertia"], 80.0)
    assert_allclose([flows[n] for n in names if not n.startswith("engine.")], 0.0, atol=1e-12)
    with pytest.raises(ParameterError, match="idle_speed"):
        clutch.regimes.standstill_state(-1.0)


def test_structures_and_regimes(clutch, lash_level):
    assert clutch.regimes.phases == (ClutchPhase.LOCKED, ClutchPhase.SLIPPING)
    assert clutch.regimes.exact_stick_slip
    smooth = build_model(
        "clutch-driveshaft", clutch_friction=ClutchFrictionParameters(smoothing_speed=1.0)
    )
    assert smooth.regimes.phases == (ClutchPhase.SLIPPING,)
    assert lash_level.regimes.phases == (ClutchPhase.LOCKED,)
    x = lash_level.steady_state(5.0).state_vector.copy()
    x[lash_level.regimes.phase_model().state_names.index("q_driveshaft_lash.spring")] = 0.0
    assert lash_level.regimes.regimes_at(x) == {"driveshaft_lash": "gap"}
    assert "driveshaft:0.05" in repr(lash_level)


def test_bad_configurations_are_refused():
    with pytest.raises(ModelError, match="rigid clutch"):
        build_model(
            "rigid",
            clutch_spring=DamperSpringParameters(stiffnesses=(1.0, 2.0), breakpoints=(0.1,)),
        )
    with pytest.raises(ParameterError, match="lash location 'axle'"):
        build_model("rigid", lash={"axle": 0.01})
    with pytest.raises(ParameterError, match="clutch_friction must be"):
        build_model("rigid", clutch_friction=3000.0)
    with pytest.raises(ParameterError, match="lash.width"):
        build_model("rigid", lash={"gearbox": BacklashParameters(width=-1.0)})


def test_smooth_friction_steady_state_slips_just_enough():
    friction = ClutchFrictionParameters(smoothing_speed=0.2)
    model = build_model("clutch-driveshaft", clutch_friction=friction)
    ss = model.steady_state(5.0)
    c = model.regimes.compiled(ClutchPhase.SLIPPING)
    x = ss.state_vector
    slip = c.output("engine_speed", x) - c.output("clutch_disc_speed", x)
    # the faces transmit the locked steady torque through the tanh law
    clutch_torque = build_model("clutch-driveshaft").steady_state(5.0).outputs["clutch_torque"]
    tk = friction.kinetic_torque(friction.clamp_force)
    assert_allclose(tk * np.tanh(slip / 0.2), clutch_torque, rtol=1e-9)
    # the generated system holds the tanh law: its friction input is the kinetic torque
    assert_allclose(c.rhs(x, (ss.engine_torque, tk)), 0.0, atol=1e-9)


def test_a_model_with_regimes_is_a_driveline_model(lash_level, clutch):
    """Elements make a DrivelineModel that holds its regimes: its graph and equations
    are its first clutch phase's structure, with the lash law; what only a linear
    model has refuses it by name."""
    from drivetrain.models import DrivelineModel

    for model in (lash_level, clutch):
        assert type(model) is DrivelineModel and model.regimes is not None
        assert model.equations.state_names() == model.state_names
        assert set(model.signals) <= set(model.outputs)
    assert [el.label for el in lash_level.elements] == ["driveshaft_lash"]
    assert lash_level.assembly.graph.elements["driveshaft_lash.spring"].law is not None
    assert "driveshaft_lash" in lash_level.bond_graph_dot()
    # the disc is an inertia of its own only while the clutch slips
    assert "p_clutch_friction.disc_inertia" not in clutch.state_names
    # the regimes' state space is the one of the locked structure in its steady regime
    linear = build_model("clutch-driveshaft").state_space()
    assert_allclose(lash_level.state_space().A, linear.A, rtol=1e-12, atol=1e-9)
    for what in ("numeric", "batch"):
        with pytest.raises(ModelError, match="has regimes"):
            getattr(lash_level, what)
    with pytest.raises(ModelError, match="symbolic state space is a linear model's"):
        lash_level.symbolic_state_space()
