"""``shiftmass data install hwm14 --from DIR`` and the model's errors for missing or corrupted files."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from shiftmass.cli.main import main
from shiftmass.datadir import ENV_VAR, PACKAGE_DATA, dataset_dir
from shiftmass.models.environment.hwm14 import hwm14
from shiftmass.models.environment.hwm14_files import (
    KNOWN_FILES,
    QUASI_DIPOLE_FILE,
    QUIET_FILE,
    HWM14ChecksumError,
    HWM14DataError,
    active_source,
    sha256_of,
)


@pytest.fixture()
def source(shared_data: Path) -> Path:
    """The published coefficient files, read through the data-directory setting."""
    return shared_data / "hwm14"


@pytest.fixture()
def target_root(tmp_path: Path, monkeypatch) -> Path:
    root = tmp_path / "data"
    monkeypatch.setenv(ENV_VAR, str(root))
    return root


def _copy_release(source: Path, folder: Path, skip: str | None = None) -> Path:
    folder.mkdir(parents=True)
    for known in KNOWN_FILES:
        if known.name != skip:
            shutil.copyfile(source / known.name, folder / known.name)
    return folder


def _flip_one_byte(path: Path, offset: int = 100) -> None:
    raw = bytearray(path.read_bytes())
    raw[offset] ^= 0x01
    path.write_bytes(bytes(raw))


def test_install_copies_verified_files(source, target_root, capsys):
    assert main(["data", "install", "hwm14", "--from", str(source)]) == 0
    installed = dataset_dir("hwm14")
    assert installed == target_root / "hwm14"
    for known in KNOWN_FILES:
        assert sha256_of(installed / known.name) == known.sha256
    assert not list(installed.glob("*.partial"))
    assert "3 files verified" in capsys.readouterr().out


def test_install_into_the_source_folder_itself_is_a_no_op(source, target_root):
    assert main(["data", "install", "hwm14", "--from", str(source)]) == 0
    assert main(["data", "install", "hwm14", "--from", str(dataset_dir("hwm14"))]) == 0


def test_install_refuses_a_corrupted_file(source, target_root, tmp_path, capsys):
    folder = _copy_release(source, tmp_path / "corrupt")
    _flip_one_byte(folder / QUASI_DIPOLE_FILE)
    assert main(["data", "install", "hwm14", "--from", str(folder)]) == 2
    assert not target_root.exists()
    message = capsys.readouterr().err
    known = next(f for f in KNOWN_FILES if f.name == QUASI_DIPOLE_FILE)
    assert QUASI_DIPOLE_FILE in message
    assert known.sha256 in message and sha256_of(folder / QUASI_DIPOLE_FILE) in message


def test_install_refuses_a_missing_file(source, target_root, tmp_path, capsys):
    folder = _copy_release(source, tmp_path / "partial", skip=QUIET_FILE)
    assert main(["data", "install", "hwm14", "--from", str(folder)]) == 2
    assert not target_root.exists()
    assert QUIET_FILE in capsys.readouterr().err


def test_install_from_a_folder_that_does_not_exist(target_root, tmp_path):
    assert main(["data", "install", "hwm14", "--from", str(tmp_path / "nowhere")]) == 2
    assert not target_root.exists()


def test_model_without_any_installed_copy_uses_the_packaged_files(target_root, tmp_path, monkeypatch, capsys):
    """No SHIFTMASS_DATA_DIR copy, an empty home: the files shipped inside the package are used, verified,
    and give the official check value (checkhwm14.f90 height profile, 400 km)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "empty-cache"))
    source = active_source()
    assert source.label == "package" and source.folder == PACKAGE_DATA / "hwm14"
    for known in KNOWN_FILES:
        assert sha256_of(source.folder / known.name) == known.sha256
    mer, zon = hwm14(150, 43200.0, 400.0, -45.0, -85.0, 80.0)
    assert abs(mer - 51.259) < 1.5e-3 and abs(zon + 100.946) < 1.5e-3
    assert main(["data", "status"]) == 0
    out = capsys.readouterr().out
    assert "using the package copy" in out and out.count(" ok") == 3


def test_an_incomplete_copy_is_reported_not_skipped(source, target_root, capsys):
    folder = _copy_release(source, target_root / "hwm14", skip=QUIET_FILE)
    with pytest.raises(HWM14DataError) as excinfo:
        hwm14(150, 43200.0, 300.0, 0.0, 0.0, -1.0)
    message = str(excinfo.value)
    assert str(folder) in message and QUIET_FILE in message
    assert "shiftmass data install hwm14" in message and 'wind = "corotation"' in message
    assert main(["data", "status"]) == 2
    captured = capsys.readouterr()
    assert "MISSING" in captured.out and str(folder) in captured.err


def test_install_from_a_file_says_it_is_a_file(target_root, tmp_path, capsys):
    path = tmp_path / "hwm123114.bin"
    path.write_bytes(b"x")
    assert main(["data", "install", "hwm14", "--from", str(path)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert not target_root.exists()


def test_model_with_a_corrupted_file_reports_the_checksums(source, target_root):
    folder = _copy_release(source, target_root / "hwm14")
    _flip_one_byte(folder / QUIET_FILE, offset=5000)
    with pytest.raises(HWM14ChecksumError) as excinfo:
        hwm14(150, 43200.0, 300.0, 0.0, 0.0, 10.0)
    message = str(excinfo.value)
    known = next(f for f in KNOWN_FILES if f.name == QUIET_FILE)
    assert QUIET_FILE in message and known.sha256 in message and sha256_of(folder / QUIET_FILE) in message


def test_model_runs_from_an_installed_copy(source, target_root):
    assert main(["data", "install", "hwm14", "--from", str(source)]) == 0
    mer, zon = hwm14(150, 43200.0, 400.0, -45.0, -85.0, 80.0)
    assert abs(mer - 51.259) < 1.5e-3 and abs(zon + 100.946) < 1.5e-3
