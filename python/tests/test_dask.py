"""noisefield.dask: lazy arrays whose chunks are regions of one grid; Zarr; a real cluster."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest
from conftest import bits

import noisefield as nf

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")
zarr = pytest.importorskip("zarr")

import noisefield.dask as nfd  # noqa: E402

FIELD = nf.Field(kind="simplex", seed=4, wavelength=37, octaves=5, warp={"amplitude": 6})


@pytest.mark.parametrize("chunks", [64, (50, 77), ((100, 1, 99), (13, 187)), "auto", 1000])
def test_chunked_equals_one_fill(chunks) -> None:
    origin, step = (-1e7, 12.5), (0.75, -0.3)
    ref = FIELD.grid((200, 200), origin=origin, step=step)
    a = nfd.grid(FIELD, (200, 200), chunks=chunks, origin=origin, step=step)
    assert a.dtype == np.float32 and a.shape == (200, 200)
    got = a.compute(scheduler="threads")
    assert np.array_equal(bits(got), bits(ref))


def test_3d_and_slices_are_lazy_and_exact() -> None:
    f = nf.Field(kind="perlin", dims=3, seed=1, frequency=0.1, octaves=3)
    a = nfd.grid(f, (9, 40, 50), chunks=(4, 16, 16), origin=(5, 6, 7))
    ref = f.grid((9, 40, 50), origin=(5, 6, 7))
    assert np.array_equal(bits(a[3:7, 10:33, ::3].compute()), bits(ref[3:7, 10:33, ::3]))
    # The same arguments give the same graph key (deterministic names, cache-friendly).
    assert a.name == nfd.grid(f, (9, 40, 50), chunks=(4, 16, 16), origin=(5, 6, 7)).name
    assert a.name != nfd.grid(f, (9, 40, 50), chunks=(4, 16, 16)).name


def test_recipe_dict_accepted_and_errors() -> None:
    a = nfd.grid({"kind": "value", "dims": 2, "frequency": 0.2}, (10, 10), chunks=3)
    assert np.array_equal(
        bits(a.compute()), bits(nf.Field(kind="value", frequency=0.2).grid((10, 10)))
    )
    with pytest.raises(ValueError, match="shape"):
        nfd.grid(FIELD, (10, 10, 10), chunks=4)
    with pytest.raises(ValueError, match="chunks"):
        nfd.grid(FIELD, (10, 10), chunks=(3, 4, 5))


def test_to_zarr_round_trip(tmp_path) -> None:
    a = nfd.grid(FIELD, (130, 170), chunks=(64, 64))
    path = str(tmp_path / "f.zarr")
    a.to_zarr(path)
    back = np.asarray(zarr.open_array(path, mode="r")[...])
    assert np.array_equal(bits(back), bits(FIELD.grid((130, 170))))


@pytest.fixture(scope="module")
def cluster():
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=40,
        ) as c,
        distributed.Client(c) as client,
    ):
        yield c, client


def test_distributed_two_processes(cluster) -> None:
    _, client = cluster
    a = nfd.grid(FIELD, (300, 260), chunks=(64, 64), origin=(3.5, 1e5))
    got = client.compute(a).result()
    assert np.array_equal(bits(got), bits(FIELD.grid((300, 260), origin=(3.5, 1e5))))
    # both workers took part
    pids = client.run(os.getpid)
    assert len(set(pids.values())) == 2


def test_worker_killed_mid_computation(cluster) -> None:
    _, client = cluster
    # ~100 chunks of real work: enough that a kill lands while chunks are still running.
    f = nf.Field(
        kind="simplex",
        seed=8,
        wavelength=50,
        octaves=10,
        warp={"amplitude": 9, "octaves": 3, "iterations": 2},
    )
    shape, chunks = (640, 640), (64, 64)
    ref = f.grid(shape)
    a = nfd.grid(f, shape, chunks=chunks)
    persisted = a.persist()
    futs = distributed.futures_of(persisted)
    deadline = time.monotonic() + 60
    while sum(fu.status == "finished" for fu in futs) < 5 and time.monotonic() < deadline:
        time.sleep(0.01)
    done_before = sum(fu.status == "finished" for fu in futs)
    assert done_before < len(futs), "the computation finished before the kill; make it larger"
    # Kill (SIGKILL) the worker process that holds finished chunks: they are lost with it and
    # must be recomputed elsewhere, as must the chunks it was running.
    who = client.who_has(futs)
    holders = [w for ws in who.values() for w in ws]
    victim = max(set(holders), key=holders.count)
    pids = client.run(os.getpid)
    os.kill(pids[victim], signal.SIGKILL)
    print(f"killed {victim} after {done_before} of {len(futs)} chunks")
    got = persisted.compute()
    assert np.array_equal(bits(got), bits(ref))
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it


def test_zarr_command_on_the_cluster(cluster, tmp_path) -> None:
    c, _ = cluster
    from noisefield.__main__ import main

    out = tmp_path / "c.zarr"
    rc = main(
        [
            "zarr",
            FIELD.to_json(),
            "--shape",
            "150x130",
            "--chunks",
            "40",
            "-o",
            str(out),
            "--scheduler",
            c.scheduler_address,
            "-q",
        ]
    )
    assert rc == 0
    back = np.asarray(zarr.open_array(str(out), mode="r")[...])
    assert np.array_equal(bits(back), bits(FIELD.grid((150, 130))))


def test_zero_or_negative_chunks_are_refused_with_the_argument() -> None:
    f = nf.Field(kind="value")
    for bad in (0, -4, (0, 5), ((5, 0), (10,))):
        with pytest.raises(ValueError, match=r"argument `chunks`.*at least 1"):
            nfd.grid(f, (10, 10), chunks=bad)  # type: ignore[arg-type]
