"""``shiftmass run / sweep / summary``: kill and resume, failed samples, bad input, sweeps with common random
numbers, quiet and progress output."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from campaign_support import (alive, assert_bit_identical, descendants, kill_when, quick_scenario, shiftmass_command,
                              wait_until, write_scenario)
from shiftmass.cli.main import main
from shiftmass.simulation.campaign import load_campaign, run_campaign
from shiftmass.simulation.statistics import requirement_met
from shiftmass.simulation.storage import CampaignStore

ENVELOPE = "left the valid envelope (rate or travel limit)"
TUMBLING = {"dispersions.initial_rate_deg_s": {"distribution": "uniform", "low": 0.0, "high": 100.0}}


def test_sigkill_mid_campaign_then_same_command_resumes_to_identical_results(tmp_path):
    scenario = quick_scenario(samples=24, batch_size=2)
    path = write_scenario(scenario, tmp_path)
    out = tmp_path / "campaign"
    command = shiftmass_command("run", str(path), "--out", str(out), "--executor", "processes", "--workers", "1",
                                "--quiet")
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    store = CampaignStore(out)
    workers = set()

    def first_batch_written() -> bool:
        workers.update(descendants(process.pid))
        return len(store.completed_batches()) >= 1

    kill_when(process, first_batch_written, timeout=120)
    written = store.completed_batches()
    assert 1 <= len(written) < 12, written
    assert workers and wait_until(lambda: not any(alive(pid) for pid in workers), timeout=15), "orphaned workers"

    resumed = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert resumed.returncode == 0, resumed.stderr
    assert resumed.stdout == "" and resumed.stderr == ""  # --quiet
    result = load_campaign(out, lazy=False)
    assert result["sample"].values.tolist() == list(range(24))  # none lost, none duplicated
    assert not list(store.batch_dir.glob("*.tmp"))
    expected = load_campaign(run_campaign(scenario, tmp_path / "uninterrupted", "serial", progress=False), lazy=False)
    assert_bit_identical(expected, result)


def test_failed_sample_is_carried_through_and_reported(tmp_path, capsys):
    path = write_scenario(quick_scenario(samples=6, batch_size=3, **TUMBLING), tmp_path)
    out = tmp_path / "campaign"
    assert main(["run", str(path), "--out", str(out), "--executor", "serial", "--quiet"]) == 0
    results = load_campaign(out, lazy=False)
    failed = results["status"].values != 0
    assert failed.tolist() == [False] * 5 + [True]  # sample 5 starts above the rate envelope
    assert results["reason"].values[5] == ENVELOPE and results["failure_time"].values[5] > 0
    assert np.isnan(results["euler"].values[5, -1]).all() and np.isfinite(results["euler"].values[4]).all()
    assert results["failed"].values.tolist() == failed.tolist()
    yaw_error = results["max_abs_euler"].sel(axis="yaw").values
    assert np.isnan(yaw_error[5]) and np.isfinite(yaw_error[:5]).all()  # no finite-prefix maximum
    # "80 % of runs within any limit, 50 % confidence" needs the largest of 6: the diverged one, +∞
    check = requirement_met(yaw_error, 1e30, coverage=0.8, confidence=0.5, failed=failed)
    assert not check.met and check.n_exceeding == 1 and check.bound == np.inf
    assert requirement_met(yaw_error[:5], 1e30, coverage=0.8, confidence=0.5).met  # what dropping it would claim
    capsys.readouterr()
    assert main(["summary", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert (summary["samples"], summary["succeeded"], summary["failed"]) == (6, 5, 1)
    assert summary["failures"] == {ENVELOPE: 1}
    yaw = summary["metrics"]["max_abs_euler[yaw]"]
    assert (yaw["n_total"], yaw["n_failed"], yaw["n_censored"]) == (6, 1, 0)  # the failed sample is not dropped
    assert yaw["three_sigma"]["value"] is None and yaw["tolerance_99_95"]["n_needed"] == 299
    settling = summary["metrics"]["stabilisation_time"]
    assert settling["n_total"] == 6 and settling["n_failed"] == 1
    assert main(["summary", str(out)]) == 0
    table = capsys.readouterr().out
    assert "max_abs_euler[yaw]" in table and f"1 × {ENVELOPE}" in table


@pytest.mark.parametrize("content, message", [
    ('[scenario]\nname = "x"\n[host]\nkind = "sphere"\nradius_m = 0.1\nradius_cm = 3\n', "radius_cm"),
    ("[scenario\nname = 1\n", "not valid TOML"),
    ('[scenario]\nname = "x"\n[host]\nkind = "sphere"\nradius_m = "ten"\n', "host.radius_m"),
    ('[scenario]\nname = "x"\n[host]\nkind = "sphere"\nradius_m = -0.1\n', "host.radius_m"),
])
def test_bad_scenario_gives_one_message_exit_2_and_writes_nothing(tmp_path, capsys, content, message):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    out = tmp_path / "campaign"
    for command in (["run", str(path)], ["sweep", str(path), "--set", "controller.damping=0.5,0.7"]):
        assert main([*command, "--out", str(out), "--executor", "serial"]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and message in captured.err
        assert captured.err.startswith(f"shiftmass {command[0]}: error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_bad_command_line_values_exit_2_and_write_nothing(tmp_path, capsys):
    path = write_scenario(quick_scenario(samples=2, batch_size=1), tmp_path)
    out = str(tmp_path / "campaign")
    cases = [
        (["run", str(tmp_path / "missing.toml"), "--out", out], "missing.toml"),
        (["run", str(path), "--out", out, "--executor", "serial", "--workers", "2"], "exactly 1"),
        (["run", str(path), "--out", out, "--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs --executor dask"),
        (["sweep", str(path), "--out", out, "--set", "campaign.seed=1,2"], "common random numbers"),
        (["sweep", str(path), "--out", out, "--set", "controller.damping"], "expected KEY=V1,V2"),
        (["sweep", str(path), "--out", out, "--set", "controller.dampin=0.5"], "dampin"),
        (["summary", out], "no such campaign directory"),
    ]
    for arguments, message in cases:
        assert main(arguments) == 2, arguments
        assert message in capsys.readouterr().err, arguments
    with pytest.raises(SystemExit) as exit_info:
        main(["run", str(path), "--samples", "0"])
    assert exit_info.value.code == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scenario.toml"]


def test_rerun_with_other_settings_is_refused_unless_overwrite(tmp_path, capsys):
    path = write_scenario(quick_scenario(samples=2, batch_size=1), tmp_path)
    out = tmp_path / "campaign"
    assert main(["run", str(path), "--out", str(out), "--executor", "serial"]) == 0
    captured = capsys.readouterr()
    assert captured.out.strip() == str(out) and "samples" in captured.err  # path on stdout, progress on stderr
    assert main(["run", str(path), "--out", str(out), "--executor", "serial", "--quiet"]) == 0  # complete: no-op
    assert capsys.readouterr().out == ""
    assert main(["run", str(path), "--out", str(out), "--samples", "3", "--executor", "serial"]) == 2
    assert "holds a different campaign" in capsys.readouterr().err
    assert main(["run", str(path), "--out", str(out), "--samples", "3", "--executor", "serial", "--overwrite",
                 "--quiet"]) == 0
    assert load_campaign(out)["sample"].values.tolist() == [0, 1, 2]


def test_sweep_uses_common_random_numbers_and_is_summarised(tmp_path, capsys):
    path = write_scenario(quick_scenario(samples=3, batch_size=2), tmp_path)
    out = tmp_path / "sweep"
    assert main(["sweep", str(path), "--set", "controller.damping=0.5,0.9", "--set", "estimate.cd=2.0,2.4",
                 "--out", str(out), "--executor", "serial", "--quiet"]) == 0
    record = json.loads((out / "sweep.json").read_text())
    names = [point["directory"] for point in record["points"]]
    assert names == ["000_controller.damping=0.5_estimate.cd=2.0", "001_controller.damping=0.5_estimate.cd=2.4",
                     "002_controller.damping=0.9_estimate.cd=2.0", "003_controller.damping=0.9_estimate.cd=2.4"]
    assert record["points"][3]["overrides"] == {"controller.damping": 0.9, "estimate.cd": 2.4}
    points = [load_campaign(out / name, lazy=False) for name in names]
    for point in points[1:]:
        for draw in ("draw_cd", "draw_argument_of_latitude_rad"):
            np.testing.assert_array_equal(point[draw].values, points[0][draw].values)  # same dispersions
        assert not np.array_equal(point["euler"].values, points[0]["euler"].values)  # other design
    assert main(["summary", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert [point["directory"] for point in summary["points"]] == names
    assert all(point["samples"] == 3 for point in summary["points"])
    assert main(["sweep", str(path), "--set", "controller.damping=0.5,0.8", "--out", str(out), "--executor",
                 "serial", "--quiet"]) == 2
    assert "holds a different sweep" in capsys.readouterr().err
