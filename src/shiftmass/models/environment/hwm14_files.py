"""HWM14 coefficient files: the known release, checksum verification, parsing and the per-process cache.

The three NRL files (``hwm123114.bin``, ``dwm07b104i.dat``, ``gd2qd.dat``) ship inside the package
(``shiftmass/data/hwm14``, with PROVENANCE.md); ``SHIFTMASS_DATA_DIR`` or a copy installed with
``shiftmass data install`` overrides them (``shiftmass.datadir.resolve_dataset``). Every load verifies
size and sha256. Layouts follow
MODEL.md §2. Parsed values are converted to SI once, here: spline knots km → m, the DWM07 width
(4.0, km and degrees) → m and rad.
"""

from __future__ import annotations

import functools
import hashlib
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shiftmass.datadir import DataSource, resolve_dataset

DATASET = "hwm14"
QUIET_FILE = "hwm123114.bin"
DISTURBANCE_FILE = "dwm07b104i.dat"
QUASI_DIPOLE_FILE = "gd2qd.dat"


@dataclass(frozen=True)
class KnownFile:
    """One file of the known coefficient release (sizes and sha256 from PROVENANCE.md)."""

    name: str
    size: int
    sha256: str


KNOWN_FILES: tuple[KnownFile, ...] = (
    KnownFile(QUIET_FILE, 193608, "6e445f8337c7efc815b7ff7f9f967d8a9a16b469d93df9c46e54930553beb906"),
    KnownFile(DISTURBANCE_FILE, 4848, "f2b8eff002d55b0f6d49d202c73b7a9cb6685f2c6bb57f1291a2adc7aa07cf4f"),
    KnownFile(QUASI_DIPOLE_FILE, 1500, "6bb1f2384e30b409240ee92c32726ed2a3d73eb550c05e0969d1178032319804"),
)

INSTALL_HINT = (
    "Complete or remove that copy: `shiftmass data install hwm14 --from DIR` "
    "(DIR holding " + ", ".join(f.name for f in KNOWN_FILES) + ") installs a verified set, "
    "and without any copy outside the package the files shipped with shiftmass are used "
    "(`shiftmass data status` shows which); "
    'or choose wind = "corotation" in the scenario.'
)

KM = 1.0e3  # m per km (the files give altitudes in km)


class HWM14DataError(FileNotFoundError):
    """An HWM14 coefficient file is missing from the data directory."""


class HWM14ChecksumError(ValueError):
    """An HWM14 coefficient file does not match the known release (size or sha256)."""


def sha256_of(path: Path) -> str:
    """Hex sha256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def missing_files(directory: Path) -> list[Path]:
    """Paths of the known files that do not exist in ``directory``."""
    return [directory / f.name for f in KNOWN_FILES if not (directory / f.name).is_file()]


def verify_file(path: Path, known: KnownFile) -> None:
    """Raise :class:`HWM14ChecksumError` unless ``path`` has the size and sha256 of ``known``."""
    size = path.stat().st_size
    actual = sha256_of(path)
    if size != known.size or actual != known.sha256:
        raise HWM14ChecksumError(
            f"HWM14 coefficient file {path} is corrupted or not the known release: "
            f"expected sha256 {known.sha256} ({known.size} bytes), "
            f"actual sha256 {actual} ({size} bytes)"
        )


def require_dataset(directory: Path) -> None:
    """Check that all three files exist in ``directory`` and match the known release.

    Raises :class:`HWM14DataError` (naming the missing files, the folder and how to install them)
    or :class:`HWM14ChecksumError`.
    """
    missing = missing_files(directory)
    if missing:
        names = ", ".join(p.name for p in missing)
        raise HWM14DataError(
            f"HWM14 coefficient file(s) {names} not found in {directory} "
            f"(looked for {', '.join(str(p) for p in missing)}). {INSTALL_HINT}"
        )
    for known in KNOWN_FILES:
        verify_file(directory / known.name, known)


@dataclass(frozen=True)
class QuietCoefficients:
    """Quiet-time model coefficients (MODEL.md §2.1), SI altitudes.

    ``orders`` is (S_a, N_a, M_p, S_p, N_p, L_t, S_t, N_t), shared by all levels; ``nmax``/``mmax`` the
    Legendre degree/order; ``knots_m`` the B-spline knots (m); ``coefficients`` the (levels, nbf) matrix.
    """

    orders: tuple[int, ...]
    nmax: int
    mmax: int
    spline_degree: int
    knots_m: np.ndarray
    coefficients: np.ndarray
    e1: np.ndarray
    e2: np.ndarray


@dataclass(frozen=True)
class DisturbanceCoefficients:
    """DWM07 coefficients (MODEL.md §2.2): per coupled term i, the VSH term index (-1 = none), the Kp
    basis index (-1 = none), whether the latitude mask applies, and the coefficient C_i (m/s)."""

    nmax: int
    mmax: int
    term_index: np.ndarray
    kp_index: np.ndarray
    masked: np.ndarray
    coefficients: np.ndarray
    taper_width_m: float
    mask_width_rad: float


@dataclass(frozen=True)
class QuasiDipoleCoefficients:
    """Geodetic → quasi-dipole expansion (MODEL.md §2.3): X, Y, Z coefficients in the file's term order."""

    nmax: int
    mmax: int
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray


@dataclass(frozen=True)
class HWM14Coefficients:
    """All three parsed coefficient files."""

    quiet: QuietCoefficients
    disturbance: DisturbanceCoefficients
    quasi_dipole: QuasiDipoleCoefficients


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=array.dtype)
    array.setflags(write=False)
    return array


class _Stream:
    """Sequential little-endian reader over a raw byte string."""

    def __init__(self, raw: bytes, name: str):
        self.raw, self.name, self.pos = raw, name, 0

    def read(self, dtype: str, count: int) -> np.ndarray:
        item = np.dtype(dtype)
        end = self.pos + item.itemsize * count
        if end > len(self.raw):
            raise ValueError(f"{self.name}: unexpected end of file at byte {self.pos}")
        values = np.frombuffer(self.raw, dtype=item, count=count, offset=self.pos)
        self.pos = end
        return values


def _fortran_records(raw: bytes, name: str) -> list[bytes]:
    """Payloads of a Fortran unformatted sequential file (int32 length markers around each record)."""
    records, pos = [], 0
    while pos < len(raw):
        (length,) = struct.unpack_from("<i", raw, pos)
        (trailer,) = struct.unpack_from("<i", raw, pos + 4 + length)
        if trailer != length:
            raise ValueError(f"{name}: record markers {length} and {trailer} disagree at byte {pos}")
        records.append(raw[pos + 4 : pos + 4 + length])
        pos += length + 8
    return records


def parse_quiet(raw: bytes) -> QuietCoefficients:
    """Parse ``hwm123114.bin`` (MODEL.md §2.1)."""
    stream = _Stream(raw, QUIET_FILE)
    nbf, maxs, maxm, maxl, maxn, ncomp = (int(v) for v in stream.read("<i4", 6))
    nlev, degree = (int(v) for v in stream.read("<i4", 2))
    knots = np.array(stream.read("<f8", nlev + degree + 1))
    knots[degree] = 0.0  # MODEL.md §2.1 item 3: t_3 = 0
    blocks, orders = [], set()
    for _ in range(nlev - degree):
        orders.add(tuple(int(v) for v in stream.read("<i4", ncomp)))
        count = int(stream.read("<i4", 1)[0])
        blocks.append(stream.read("<f8", count))
    e1 = stream.read("<f8", 5)
    e2 = stream.read("<f8", 5)
    if len(orders) != 1 or any(len(b) != nbf for b in blocks):
        raise ValueError(f"{QUIET_FILE}: levels differ in order vector or coefficient count")
    (order,) = orders
    return QuietCoefficients(
        orders=order[:8],
        nmax=maxn,
        mmax=max(maxm, maxl),
        spline_degree=degree,
        knots_m=_frozen(knots * KM),
        coefficients=_frozen(np.vstack(blocks)),
        e1=_frozen(np.array(e1)),
        e2=_frozen(np.array(e2)),
    )


def parse_disturbance(raw: bytes) -> DisturbanceCoefficients:
    """Parse ``dwm07b104i.dat`` (MODEL.md §2.2). Index value 999 ("none") becomes -1."""
    header, triplets, coefficients, width = _fortran_records(raw, DISTURBANCE_FILE)
    nterm, mmax, nmax = (int(v) for v in np.frombuffer(header, "<i4"))
    table = np.frombuffer(triplets, "<i4").reshape(nterm, 3)
    none = 999
    twidth = float(np.frombuffer(width, "<f4")[0])  # km for the height taper, degrees for the mask
    return DisturbanceCoefficients(
        nmax=nmax,
        mmax=mmax,
        term_index=_frozen(np.where(table[:, 0] == none, -1, table[:, 0])),
        kp_index=_frozen(np.where(table[:, 1] == none, -1, table[:, 1])),
        masked=_frozen(table[:, 2] != none),
        coefficients=_frozen(np.frombuffer(coefficients, "<f4").astype(np.float64)),
        taper_width_m=twidth * KM,
        mask_width_rad=float(np.deg2rad(twidth)),
    )


def parse_quasi_dipole(raw: bytes) -> QuasiDipoleCoefficients:
    """Parse ``gd2qd.dat`` (MODEL.md §2.3); the epoch and altitude of record 1 are informational only."""
    header, expansion = _fortran_records(raw, QUASI_DIPOLE_FILE)
    nmax, mmax, nterm = (int(v) for v in np.frombuffer(header[:12], "<i4"))
    xyz = np.frombuffer(expansion, "<f8").reshape(3, nterm)  # column-major (nterm, 3) = row-major (3, nterm)
    return QuasiDipoleCoefficients(
        nmax=nmax, mmax=mmax, x=_frozen(xyz[0]), y=_frozen(xyz[1]), z=_frozen(xyz[2])
    )


@functools.lru_cache(maxsize=4)
def _load(directory: Path) -> HWM14Coefficients:
    require_dataset(directory)
    return HWM14Coefficients(
        quiet=parse_quiet((directory / QUIET_FILE).read_bytes()),
        disturbance=parse_disturbance((directory / DISTURBANCE_FILE).read_bytes()),
        quasi_dipole=parse_quasi_dipole((directory / QUASI_DIPOLE_FILE).read_bytes()),
    )


def active_source() -> DataSource:
    """Where the coefficients are read from: ``SHIFTMASS_DATA_DIR/hwm14``, the user cache or the package
    (the first holding any of the three files; see ``shiftmass.datadir``)."""
    return resolve_dataset(DATASET, tuple(f.name for f in KNOWN_FILES))


def load_coefficients(directory: Path | None = None) -> HWM14Coefficients:
    """Verified, parsed coefficients from ``directory`` (default :func:`active_source`).

    Parsed once per process and folder; failures are not cached, so installing the files fixes the
    next call.
    """
    folder = Path(directory) if directory is not None else active_source().folder
    return _load(folder.resolve())
