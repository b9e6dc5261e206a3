"""Sweep designs: parsing of --vary, grid product, list, Latin hypercube, Monte Carlo."""

import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from drivetrain.errors import ParameterError
from drivetrain.sweep import (
    Design,
    Vary,
    grid_design,
    latin_hypercube,
    list_design,
    make_design,
    monte_carlo,
    parse_vary,
)

# -- parsing ---------------------------------------------------------------------------


def test_range_with_count_is_evenly_spaced_including_both_ends():
    v = parse_vary("clutch.stiffness=300:700:5")
    assert (v.name, v.start, v.stop, v.count) == ("clutch.stiffness", 300.0, 700.0, 5)
    assert_allclose(v.grid_values(), [300.0, 400.0, 500.0, 600.0, 700.0], rtol=0, atol=1e-12)


def test_explicit_values_and_exponent_notation():
    v = parse_vary(" driveshaft.stiffness = 7e3, 1.0e4 ,13000 ")
    assert v.name == "driveshaft.stiffness"
    assert_allclose(v.grid_values(), [7000.0, 10000.0, 13000.0], rtol=0)


def test_single_value_is_a_list_of_one():
    assert_allclose(parse_vary("clutch.damping=12").grid_values(), [12.0], rtol=0)


def test_range_without_count_is_for_random_designs():
    v = parse_vary("clutch.damping=5:20")
    assert v.bounds() == (5.0, 20.0)
    with pytest.raises(ParameterError, match="COUNT"):
        v.grid_values()


@pytest.mark.parametrize(
    "text, match",
    [
        ("clutch.stiffness", "expected NAME=START:STOP:COUNT"),
        ("=1,2", "expected NAME"),
        ("clutch.stiffness=", "expected NAME"),
        ("clutch.stiffness=300:700:5:2", "expected NAME"),
        ("clutch.stiffness=300:abc:5", "STOP 'abc' is not a number"),
        ("clutch.stiffness=300:700:2.5", "COUNT '2.5' is not an integer"),
        ("clutch.stiffness=300:700:1", "COUNT = 1 must be >= 2"),
        ("clutch.stiffness=700:300:5", "START must be below STOP"),
        ("clutch.stiffness=1,,2", "empty value"),
        ("clutch.stiffness=1:2,3", "either ':'"),
        ("clutch.stiffness=inf:700:3", "not a finite number"),
    ],
)
def test_malformed_specs_name_the_problem(text, match):
    with pytest.raises(ParameterError, match=match):
        parse_vary(text)


def test_unknown_name_lists_close_matches():
    match = r"unknown parameter 'clutch\.stifness'.*clutch\.stiffness"
    with pytest.raises(ParameterError, match=match):
        parse_vary("clutch.stifness=300:700:5")


def test_physical_bound_is_enforced_with_the_allowed_values():
    with pytest.raises(ParameterError, match=r"clutch\.stiffness = -5\.0 is not allowed.*> 0"):
        parse_vary("clutch.stiffness=-5,300")
    with pytest.raises(ParameterError, match=r"clutch\.stiffness = 0\.0 is not allowed"):
        parse_vary("clutch.stiffness=0:700:3")


def test_parameters_that_are_not_numbers_cannot_be_varied():
    with pytest.raises(ParameterError, match="gearbox.ratios cannot be varied"):
        parse_vary("gearbox.ratios=1,2")
    with pytest.raises(ParameterError, match="engine_map.fit cannot be varied"):
        Vary("engine_map.fit", values=(1.0,))


def test_vary_needs_values_or_a_range():
    with pytest.raises(ParameterError, match="neither"):
        Vary("clutch.stiffness")
    with pytest.raises(ParameterError, match="both"):
        Vary("clutch.stiffness", values=(1.0,), start=1.0, stop=2.0)


# -- grid and list -----------------------------------------------------------------------


def test_grid_is_the_cartesian_product_last_parameter_fastest():
    d = grid_design(
        ["clutch.stiffness=300:700:3", "driveshaft.damping=100,200", "vehicle.mass=1000,1200"]
    )
    a, b, c = [300.0, 500.0, 700.0], [100.0, 200.0], [1000.0, 1200.0]
    expected = np.array(list(itertools.product(a, b, c)))
    assert d.kind == "grid"
    assert len(d) == 3 * 2 * 2
    assert d.names == ("clutch.stiffness", "driveshaft.damping", "vehicle.mass")
    assert_allclose(d.values, expected, rtol=0, atol=1e-12)


def test_grid_from_a_mapping_of_values():
    d = grid_design({"clutch.stiffness": [400, 600], "clutch.damping": np.array([8.0, 10.0, 12.0])})
    assert len(d) == 6
    assert_allclose(d.column("clutch.damping"), [8, 10, 12, 8, 10, 12], rtol=0)


def test_list_design_zips_the_values():
    d = list_design(["clutch.stiffness=400,500,600", "clutch.damping=8,9,10"])
    assert d.kind == "list"
    assert_allclose(d.values, [[400, 8], [500, 9], [600, 10]], rtol=0)


def test_list_design_needs_equal_lengths_and_explicit_values():
    with pytest.raises(ParameterError, match="equally many values"):
        list_design({"clutch.stiffness": [1, 2, 3], "clutch.damping": [1, 2]})
    with pytest.raises(ParameterError, match="explicit values"):
        list_design(["clutch.stiffness=300:700:3"])


def test_a_parameter_varied_twice_is_refused():
    with pytest.raises(ParameterError, match="more than once: clutch.stiffness"):
        grid_design(["clutch.stiffness=1,2", "clutch.stiffness=3,4"])


def test_design_values_are_read_only_and_validated():
    d = grid_design(["clutch.stiffness=1,2"])
    with pytest.raises(ValueError):
        d.values[0, 0] = 5.0
    with pytest.raises(ParameterError, match="is not allowed"):
        Design("list", ("clutch.stiffness",), np.array([[1.0], [-1.0]]))
    with pytest.raises(ParameterError, match="shape"):
        Design("list", ("clutch.stiffness", "clutch.damping"), np.ones((3, 1)))


# -- Latin hypercube and Monte Carlo -----------------------------------------------------


def test_latin_hypercube_has_one_variant_in_every_stratum():
    n = 40
    lo = np.array([300.0, 5.0, 1000.0])
    hi = np.array([700.0, 20.0, 1500.0])
    d = latin_hypercube(
        {"clutch.stiffness": (300, 700), "clutch.damping": (5, 20), "vehicle.mass": (1000, 1500)},
        samples=n,
        seed=3,
    )
    assert d.kind == "lhs" and d.seed == 3 and len(d) == n
    strata = np.floor((d.values - lo) / (hi - lo) * n).astype(int)
    for j in range(3):
        assert_array_equal(np.sort(strata[:, j]), np.arange(n))


def test_monte_carlo_stays_inside_the_ranges_and_fills_them():
    spec = ["clutch.stiffness=300:700", "driveshaft.damping=100:300"]
    d = monte_carlo(spec, samples=4000, seed=9)
    lo, hi = np.array([300.0, 100.0]), np.array([700.0, 300.0])
    assert np.all(d.values >= lo) and np.all(d.values <= hi)
    # a uniform sample: the mean is the midpoint within a few standard errors
    se = (hi - lo) / np.sqrt(12 * 4000)
    assert_allclose(d.values.mean(axis=0), (lo + hi) / 2, rtol=0, atol=float(4 * se.max()))


@pytest.mark.parametrize("make", [latin_hypercube, monte_carlo])
def test_random_designs_are_reproducible_from_the_seed(make):
    spec = ["clutch.stiffness=300:700", "clutch.damping=5:20"]
    a, b, c = make(spec, 25, seed=11), make(spec, 25, seed=11), make(spec, 25, seed=12)
    assert_array_equal(a.values, b.values)
    assert not np.allclose(a.values, c.values)


def test_monte_carlo_uses_numpy_default_rng():
    d = monte_carlo({"clutch.stiffness": (300, 700)}, samples=5, seed=2)
    expected = 300 + 400 * np.random.default_rng(2).random((5, 1))
    assert_allclose(d.values, expected, rtol=1e-15)


def test_random_designs_need_ranges_without_count():
    with pytest.raises(ParameterError, match="need a range START:STOP"):
        latin_hypercube(["clutch.stiffness=300:700:5"], 10)
    with pytest.raises(ParameterError, match="need a range START:STOP"):
        monte_carlo(["clutch.stiffness=300,700"], 10)


@pytest.mark.parametrize("samples", [0, -3, 2.5, True])
def test_samples_must_be_a_positive_integer(samples):
    with pytest.raises(ParameterError, match="samples"):
        monte_carlo(["clutch.stiffness=300:700"], samples)


def test_make_design_dispatches_and_checks_options():
    specs = [parse_vary("clutch.stiffness=300:700")]
    assert make_design(specs, "mc", samples=7, seed=1).kind == "mc"
    assert len(make_design([parse_vary("clutch.stiffness=1,2,3")], "grid")) == 3
    with pytest.raises(ParameterError, match="needs the number of variants"):
        make_design(specs, "lhs")
    with pytest.raises(ParameterError, match="belong to the lhs and mc"):
        make_design([parse_vary("clutch.stiffness=1,2")], "grid", samples=3)
    with pytest.raises(ParameterError, match="allowed: grid, list, lhs, mc"):
        make_design(specs, "sobol")


def test_a_lash_parameter_is_a_variable_with_its_unit_and_bound():
    """lash.<location>.<field>: a field of BacklashParameters, checked as the vehicle
    set's parameters are (a sweep of a model with that lash varies it)."""
    from drivetrain.sweep.designs import variable_info

    design = grid_design({"lash.driveshaft.width": [0.01, 0.03]})
    assert design.names == ("lash.driveshaft.width",)
    assert variable_info("lash.gearbox.contact_stiffness").unit == "N m/rad"
    assert variable_info("lash.driveshaft.width").unit == "rad"
    with pytest.raises(ParameterError, match="location of gearbox, final_drive, driveshaft"):
        grid_design({"lash.axle.width": [0.01]})
    with pytest.raises(ParameterError, match="field of width, contact_stiffness"):
        grid_design({"lash.driveshaft.gap": [0.01]})
    with pytest.raises(ParameterError, match=r"lash.driveshaft.width = -0.01"):
        grid_design({"lash.driveshaft.width": [-0.01, 0.02]})


def test_one_variant_of_each_sign_pattern_stands_for_the_structures_of_a_design():
    from drivetrain.sweep.regimes import structure_representatives

    values = np.array([[1.0, 2.0], [2.0, 0.0], [3.0, 2.5], [4.0, -1.0], [5.0, 0.0], [-1.0, 1.0]])
    assert structure_representatives(values).tolist() == [0, 1, 3, 5]
    assert structure_representatives(np.zeros((0, 2))).tolist() == []


def test_a_variant_changes_the_numbers_of_the_model_s_own_elements():
    from drivetrain.components.dual_mass import DualMassFlywheelParameters
    from drivetrain.models import build_model
    from drivetrain.sweep.designs import variable_info
    from drivetrain.sweep.regimes import RegimeSweepSpec

    flywheel = DualMassFlywheelParameters(primary_inertia=0.14, secondary_inertia=0.08,
                                          stiffness=350.0, damping=1.5)
    spec = RegimeSweepSpec.of(build_model("clutch-driveshaft", dual_mass=flywheel))
    variant = spec.build({"dual_mass_flywheel.stiffness": 333.0, "clutch.damping": 7.0})
    assert variant.regimes.dual_mass.stiffness == 333.0 and variant.regimes.dual_mass.damping == 1.5
    assert variant.vehicle.clutch.damping == 7.0
    # another value, the same structure: its kernels serve the variant
    assert variant.regimes.plan_key() == spec.base.regimes.plan_key()
    with pytest.raises(ParameterError, match="dual_mass_flywheel.stiffness"):
        spec.build({"dual_mass_flywheel.stiffness": -1.0})
    info = variable_info("clutch_friction.clamp_force")
    assert info.unit == "N" and info.bound.name == "POSITIVE"
