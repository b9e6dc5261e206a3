"""A sweep on a Dask cluster of worker processes equals the same sweep in-process.

The test starts a ``dask.distributed.LocalCluster`` with two worker processes (one
thread each), so the chunks really travel: each worker unpickles the spec (model
name, vehicle parameters, gear), rebuilds the model, loads the compiled kernel from
numba's disk cache and integrates its chunks.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from drivetrain.simulation import TipIn
from drivetrain.sweep import monte_carlo, run_sweep

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=50,
    ) as c:
        yield c


def test_cluster_results_equal_the_in_process_run(cluster):
    design = monte_carlo(
        ["clutch.stiffness=300:700", "driveshaft.stiffness=7000:13000", "vehicle.mass=1000:1500"],
        samples=60,
        seed=5,
    )
    settings = dict(maneuver=TipIn(throttle=80.0), t_end=3.0, keep_histories=[7, 41])
    local = run_sweep(design, "clutch-driveshaft", progress=False, **settings)
    remote = run_sweep(
        design,
        "clutch-driveshaft",
        scheduler=cluster.scheduler_address,
        chunk_size=16,  # four chunks over two workers
        progress=False,
        **settings,
    )
    assert remote.info["n_chunks"] == 4
    assert remote.info["scheduler"] == cluster.scheduler_address
    assert_array_equal(remote.status, local.status)
    assert list(remote.outputs) == list(local.outputs)
    for name, values in local.outputs.items():
        assert_allclose(remote.outputs[name], values, rtol=1e-12, atol=0, equal_nan=True,
                        err_msg=name)
    assert sorted(remote.histories) == [7, 41]
    for i in (7, 41):
        a, b = remote.history(i), local.history(i)
        assert_allclose(a.outputs["vehicle_acceleration"], b.outputs["vehicle_acceleration"],
                        rtol=1e-12, atol=0)
        assert a.info["parameters"] == b.info["parameters"]
    assert np.all(np.isfinite(remote.outputs["peak_acceleration"]))
    # the chunks ran in the worker processes: they hold the rebuilt model's kernel
    from distributed import Client

    with Client(cluster) as client:
        held = client.run(
            lambda: sum(key[0] == "spec" for key in __import__(
                "drivetrain.cache", fromlist=["_"])._MEMO.get("sweep kernels", ()))
        )
    assert len(held) == 2 and sum(held.values()) >= 1


def test_an_unvariable_parameter_fails_before_reaching_the_cluster(cluster):
    from drivetrain.errors import ParameterError
    from drivetrain.sweep import list_design

    with pytest.raises(ParameterError, match="cannot be varied in model 'rigid'"):
        run_sweep(list_design({"clutch.stiffness": [400.0]}), "rigid",
                  scheduler=cluster.scheduler_address, progress=False)


def test_a_sweep_with_regimes_on_the_cluster_equals_the_in_process_run(cluster):
    """The spec of a model with lash travels to the workers, which rebuild each variant
    and run it in the kernels of its structure (loaded from the cache directory)."""
    from drivetrain.models import build_model
    from drivetrain.simulation import TipOut
    from drivetrain.sweep import list_design

    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    design = list_design({"lash.driveshaft.width": [0.02, 0.04, 0.06, 0.05],
                          "clutch.damping": [5.0, 10.0, 15.0, 12.0]})
    settings = dict(maneuver=TipOut(), v0=10.0, t_end=2.0, keep_histories=[2])
    local = run_sweep(design, model, progress=False, **settings)
    remote = run_sweep(design, model, scheduler=cluster.scheduler_address, chunk_size=2,
                       progress=False, **settings)
    assert remote.info["n_chunks"] == 2 and list(remote.status) == [0, 0, 0, 0]
    assert list(remote.outputs) == list(local.outputs)
    for name, values in local.outputs.items():
        assert_allclose(remote.outputs[name], values, rtol=1e-12, atol=0, equal_nan=True,
                        err_msg=name)
    a, b = remote.history(2), local.history(2)
    assert a.events == b.events and a.info["parameters"] == b.info["parameters"]
    assert_allclose(a.outputs["vehicle_acceleration"], b.outputs["vehicle_acceleration"],
                    rtol=1e-12, atol=0)
