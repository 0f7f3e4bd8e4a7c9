"""Executors: serial, 2 local processes and a real Dask LocalCluster (2 worker processes on loopback) give
bit-identical campaigns; a Dask worker killed mid-campaign does not change the result."""

from __future__ import annotations

import os
import signal
import threading

import pytest

from campaign_support import alive, assert_bit_identical, quick_scenario, wait_until
from shiftmass.simulation.campaign import load_campaign, run_campaign
from shiftmass.simulation.executors import DaskExecutor, ProcessExecutor, SerialExecutor, make_executor
from shiftmass.simulation.storage import CampaignStore


@pytest.fixture(scope="module")
def scenario():
    return quick_scenario(samples=10, batch_size=3)


@pytest.fixture(scope="module")
def serial_result(scenario, tmp_path_factory):
    out = run_campaign(scenario, tmp_path_factory.mktemp("serial") / "campaign", "serial", progress=False)
    return load_campaign(out, lazy=False)


@pytest.fixture(scope="module")
def dask_executor():
    executor = DaskExecutor(workers=2, quiet=True)
    try:
        yield executor
    finally:
        executor.close()


def test_two_local_processes_match_serial(scenario, serial_result, tmp_path):
    out = run_campaign(scenario, tmp_path / "processes", "processes", workers=2, progress=False)
    result = load_campaign(out, lazy=False)
    assert result["sample"].values.tolist() == list(range(10))
    assert_bit_identical(serial_result, result)


def test_dask_local_cluster_matches_serial(scenario, serial_result, dask_executor, tmp_path):
    assert dask_executor.workers == 2
    addresses = dask_executor.client.scheduler_info()["workers"]
    assert all(address.startswith("tcp://127.0.0.1:") for address in addresses)
    out = run_campaign(scenario, tmp_path / "dask", dask_executor, progress=False)
    assert_bit_identical(serial_result, load_campaign(out))


def test_existing_dask_cluster_by_address_matches_serial(scenario, serial_result, dask_executor, tmp_path):
    address = dask_executor.client.scheduler.address
    with DaskExecutor(scheduler=address) as remote:
        assert not remote.local_files  # results come back to this process, which writes them
        out = run_campaign(scenario, tmp_path / "remote", remote, progress=False)
    assert_bit_identical(serial_result, load_campaign(out))


def test_dask_worker_killed_mid_campaign_gives_identical_results(serial_result, dask_executor, tmp_path):
    scenario = quick_scenario(samples=10, batch_size=1)  # samples do not depend on the batch size
    client = dask_executor.client
    pids = client.run(os.getpid)
    victim = pids[sorted(pids)[0]]
    out = tmp_path / "dask"
    store = CampaignStore(out)
    seen = {}

    def kill_after_first_batch() -> None:
        if wait_until(lambda: len(store.completed_batches()) >= 1, timeout=60):
            seen["batches"] = len(store.completed_batches())
            os.kill(victim, signal.SIGKILL)

    killer = threading.Thread(target=kill_after_first_batch)
    killer.start()
    run_campaign(scenario, out, dask_executor, progress=False)
    killer.join()
    assert 1 <= seen["batches"] < 10, "the worker must die while batches are still outstanding"
    assert wait_until(lambda: not alive(victim), timeout=10)
    result = load_campaign(out, lazy=False)
    assert result["sample"].values.tolist() == list(range(10))
    assert_bit_identical(serial_result, result)
    client.wait_for_workers(2, timeout=60)  # the nanny restarted the worker
    assert victim not in client.run(os.getpid).values()


@pytest.mark.parametrize("factory", [SerialExecutor, lambda: ProcessExecutor(2)], ids=["serial", "processes"])
def test_every_task_is_yielded_once_with_its_position(factory):
    with factory() as executor:
        results = dict(executor.imap_unordered(pow, [(base, 2) for base in range(25)]))
    assert results == {position: position**2 for position in range(25)}


def test_dask_yields_every_task_once(dask_executor):
    results = list(dask_executor.imap_unordered(pow, [(base, 3) for base in range(20)]))
    assert sorted(position for position, _ in results) == list(range(20))
    assert all(value == position**3 for position, value in results)


@pytest.mark.parametrize("kind, workers, scheduler, message", [
    ("threads", None, None, "expected one of serial, processes, dask"),
    ("serial", 2, None, "serial executor has exactly 1"),
    ("processes", 0, None, "expected an integer ≥ 1"),
    ("processes", None, "tcp://127.0.0.1:8786", "--scheduler needs --executor dask"),
    ("dask", 2, "tcp://127.0.0.1:8786", "--workers applies to a cluster started here"),
])
def test_bad_executor_settings_are_refused(kind, workers, scheduler, message):
    with pytest.raises(ValueError, match=message):
        make_executor(kind, workers, scheduler, check_only=True)
