"""Environment tracks shared between design points: a sample's track depends on its environment inputs only
(orbit, epoch, phase, activity, truth atmosphere, track settings), so sample i of every design point at one
altitude reuses one evaluation, and the results are the same bits as computing each track afresh."""

from __future__ import annotations

import numpy as np
import pytest

from shiftmass.analyses.pid_study import scenario_document
from shiftmass.simulation import engine
from shiftmass.simulation.engine import prepare, run_sample
from shiftmass.simulation.scenario import parse_scenario


def _point(mass_fraction: float, d_p: float = 0.03, altitude: float = 300.0, radius: float = 0.1):
    document = scenario_document(altitude, mass_fraction, d_p, 4, 0.25, radius, "realistic")
    document["outputs"] = {"interval_s": 30.0}
    return parse_scenario(document, source="test_track_sharing")


@pytest.fixture
def fresh_tracks(monkeypatch):
    monkeypatch.setattr(engine, "_TRACKS", type(engine._TRACKS)())
    return engine._TRACKS


def test_design_points_share_the_track_of_a_sample_and_get_the_same_bits(fresh_tracks, monkeypatch):
    points = [_point(0.02), _point(0.05, d_p=-0.01), _point(0.03, radius=0.2)]
    contexts = [prepare(point) for point in points]
    shared = []
    samples = (1, 2, 3)  # sample 0 is the nominal draw: the contexts' shared track
    for k in samples:
        tracks_before = len(fresh_tracks)
        shared.append([run_sample(point, k, context) for point, context in zip(points, contexts)])
        assert len(fresh_tracks) == tracks_before + 1  # one evaluation for the sample at all three points
    # every sample has its own environment (realistic profile), and the design points really differ
    assert not np.array_equal(shared[0][0][0].truth.coefficients, shared[1][0][0].truth.coefficients)
    assert not np.array_equal(shared[0][0][1].rows, shared[0][1][1].rows)

    monkeypatch.setattr(engine, "TRACK_CACHE_BYTES", 0)  # nothing kept: every track computed afresh
    fresh_tracks.clear()
    for k, runs in zip(samples, shared):
        for (_, result), point, context in zip(runs, points, contexts):
            _, alone = run_sample(point, k, context)
            assert len(fresh_tracks) == 0
            np.testing.assert_array_equal(alone.rows, result.rows)
            assert (alone.status, alone.failure_time is None or np.isnan(alone.failure_time)) == \
                (result.status, result.failure_time is None or np.isnan(result.failure_time))


def test_design_points_share_the_pieces_of_a_sample_built_from_its_environment(fresh_tracks, monkeypatch):
    """Sample k at two mass fractions (same host) takes the same scaled truth environment, truth and navigation
    splines and sensor noise (the objects again); a larger host has its own truth spline (its area); with
    nothing kept the runs are the same bits."""
    monkeypatch.setattr(engine, "_SHARED", type(engine._SHARED)())
    points = [_point(0.02), _point(0.05), _point(0.03, radius=0.2)]
    contexts = [prepare(point) for point in points]
    runs = [engine.build_sample(point, 2, context) for point, context in zip(points, contexts)]
    assert runs[0].truth_samples is runs[1].truth_samples is runs[2].truth_samples
    assert runs[0].navigation is runs[1].navigation is runs[2].navigation
    assert runs[0].truth is runs[1].truth and runs[2].truth is not runs[0].truth
    np.testing.assert_allclose(runs[2].truth.coefficients[:, :3], 4.0 * runs[0].truth.coefficients[:, :3], rtol=1e-12)
    np.testing.assert_array_equal(runs[0].sensors.noise, runs[1].sensors.noise)
    assert np.any(runs[0].sensors.noise != 0.0)  # the realistic profile measures with noise
    results = [run.simulate() for run in runs]
    monkeypatch.setattr(engine, "SHARED_ENTRIES", 0)  # nothing kept: every piece built afresh
    engine._SHARED.clear()
    fresh_tracks.clear()
    for point, context, result in zip(points, contexts, results):
        alone = engine.build_sample(point, 2, context)
        assert len(engine._SHARED) == 0
        np.testing.assert_array_equal(alone.simulate().rows, result.rows)


def test_the_kept_tracks_stay_within_their_memory_budget(fresh_tracks, monkeypatch):
    point = _point(0.03)
    context = prepare(point)
    size = next(iter(fresh_tracks.values()))[1]
    monkeypatch.setattr(engine, "TRACK_CACHE_BYTES", int(2.5 * size))
    for k in range(1, 6):
        run_sample(point, k, context)
        assert len(fresh_tracks) <= 2
        assert sum(entry[1] for entry in fresh_tracks.values()) <= engine.TRACK_CACHE_BYTES
    kept = list(fresh_tracks)
    assert [key[2] for key in kept] == [engine._environment_key(engine.draw_sample(point, k)) for k in (4, 5)]


def test_another_altitude_or_track_step_is_another_track(fresh_tracks):
    base = _point(0.03)
    higher = _point(0.03, altitude=350.0)
    document = scenario_document(300.0, 0.03, 0.03, 3, 0.25, 0.1, "realistic")
    document["environment"]["track_step_s"] = 5.0
    finer = parse_scenario(document, source="test_track_sharing")
    draw = engine.draw_sample(base, 1)
    tracks = [engine._track(scenario, draw) for scenario in (base, higher, finer)]
    assert len({id(track) for track in tracks}) == 3
    assert engine._track(base, draw) is tracks[0]


def test_a_sweep_gives_the_same_bits_with_its_altitudes_on_a_process_pool():
    """``shiftmass reproduce`` runs the altitudes of a sweep as tasks of a process pool (each task runs sample i
    of every design point in a row, sharing one track); the data are those of the serial sweep, to the bit."""
    from concurrent.futures import ProcessPoolExecutor

    import xarray as xr

    from shiftmass.analyses.common import altitudes_mapped_by
    from shiftmass.analyses.pid_study import sweep

    def run():
        return sweep("mass_fraction", (0.02, 0.05), {"d_p_over_radius": 0.03}, quick=True, altitudes=(300.0, 400.0),
                     samples=2, profile="realistic")

    serial = run()
    with ProcessPoolExecutor(max_workers=2) as pool, altitudes_mapped_by(pool.map):
        pooled = run()
    xr.testing.assert_identical(serial, pooled)
    assert np.isfinite(serial.shifting_range.values).all()


def test_joint_sweeps_give_each_sweep_its_own_bits_and_run_a_shared_point_once(fresh_tracks, monkeypatch):
    """Figs. 5 and 6 in one computation (``pid_study.joint_sweeps``, as ``shiftmass reproduce`` runs them, here
    from two threads): each sweep's data are those of the sweep alone, to the bit, and the design point both
    contain (m/M = 3 %, d_p = 3 % R) runs once per sample: 3 points, not 4."""
    import threading

    import xarray as xr

    from shiftmass.analyses import pid_study

    first = ("mass_fraction", (0.02, 0.03), {"d_p_over_radius": 0.03})
    second = ("d_p_over_radius", (-0.01, 0.03), {"mass_fraction": 0.03})

    def run(spec):
        return pid_study.sweep(*spec, quick=True, altitudes=(300.0,), samples=2, profile="realistic")

    alone = [run(first), run(second)]
    calls = []
    original = pid_study.run_sample
    monkeypatch.setattr(pid_study, "run_sample", lambda *args: calls.append(args[1]) or original(*args))
    together = [None, None]
    with pid_study.joint_sweeps(first, second):
        threads = [threading.Thread(target=lambda i=i, spec=spec: together.__setitem__(i, run(spec)))
                   for i, spec in enumerate((first, second))]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    assert len(calls) == 3 * 2  # 3 distinct points × 2 samples
    for mine, theirs in zip(together, alone):
        xr.testing.assert_identical(mine, theirs)


def test_a_sweep_alone_flies_each_run_once(fresh_tracks, monkeypatch):
    """Outside a joint block (the size study, ``shiftmass figure fig5`` alone) a sweep flies every design point ×
    sample once: 2 points × 2 altitudes × 2 samples = 8 runs (the sweep once flew them three times, once per
    output array)."""
    from shiftmass.analyses import pid_study

    calls = []
    original = pid_study.run_sample
    monkeypatch.setattr(pid_study, "run_sample", lambda *args: calls.append(args[1]) or original(*args))
    data = pid_study.sweep("mass_fraction", (0.02, 0.05), {"d_p_over_radius": 0.03}, quick=True,
                           altitudes=(300.0, 400.0), samples=2, profile="realistic")
    assert len(calls) == 2 * 2 * 2
    assert np.isfinite(data.shifting_range.values).all()
