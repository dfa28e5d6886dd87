"""Loaders for the experimental reference data shipped in ``benchmarks/reference/``.

The files, their columns, units, sources and transformations are described in
``benchmarks/reference/PROVENANCE.md``. Everything is read from this package's own
folder (``Path(__file__).parent / "reference"``): the project never reads data from
outside its tree at run time.

All loaders return dimensionless data as the sources tabulate it; the scaling
constants (column sizes, H) are module constants, so a scene can convert to seconds
and metres: t = T / sqrt(2 g / a) for Martin & Moyce, t = T / sqrt(g / H) for Lobovsky.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

REFERENCE_DIR = Path(__file__).parent / "reference"
DAM_BREAK_DIR = REFERENCE_DIR / "dam_break"

MARTIN_MOYCE_A = 2.25 * 0.0254
"""Martin & Moyce (1952) column width a = 2.25 in [m] (height 2a, n^2 = 2)."""

LOBOVSKY_H = 0.3
"""Lobovsky et al. (2014): initial column height H [m] (column 0.6 m long)."""
LOBOVSKY_COLUMN_LENGTH = 0.6
LOBOVSKY_TANK_LENGTH = 1.61
LOBOVSKY_GAUGE_X = {"H1": 0.3, "H2": 0.865, "H3": 1.114, "H4": 1.3625}
"""Water-level gauges: distance from the back (upstream) wall [m]."""
LOBOVSKY_GAUGE_SENSORS = {"H1": ("2",), "H2": ("3", "4"), "H3": ("3", "4"), "H4": ("4", "5")}
"""Sensor indices per gauge: file ``lobovsky_Fig16_WaterLevels_<gauge>_<sensor>.dat``."""


@dataclass(frozen=True)
class PressureSensorInfo:
    """One Lobovsky et al. (2014) pressure sensor on the downstream wall (x = 1.61 m)."""

    label: str  # the sensor's label in the paper / the file's header comment
    file_index: int  # N of lobovsky_Fig18_peak_event_5_sensors_N_decimated.dat
    z: float  # height above the bed [m]
    note: str = ""

    @property
    def path(self) -> Path:
        return DAM_BREAK_DIR / f"lobovsky_Fig18_peak_event_5_sensors_{self.file_index}_decimated.dat"


LOBOVSKY_PRESSURE_SENSORS = {
    s.label: s
    for s in (
        PressureSensorInfo("1", 5, 0.003),
        PressureSensorInfo("2", 4, 0.015),
        PressureSensorInfo("3", 2, 0.030),
        PressureSensorInfo("4", 1, 0.080),
        PressureSensorInfo(
            "2L", 3, 0.015,
            note="lateral twin of sensor 2; height taken from its label, not from the "
            "reference notes (which list four heights for five files)",
        ),
    )
}
"""Which file is which sensor: from each file's header comment (``# sensor 4`` in file
1, ..., ``# sensor 1`` in file 5); heights 0.003, 0.015, 0.03, 0.08 m for sensors 1-4.
The same mapping (files 5, 4, 2, 1 = sensors P1..P4) is used by TNL-SPH's dam-break
post-processing."""


def _read_csv_pair(name: str) -> tuple[np.ndarray, np.ndarray]:
    data = np.loadtxt(DAM_BREAK_DIR / name, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 0].copy(), data[:, 1].copy()


def _read_dat(path: Path) -> np.ndarray:
    return np.loadtxt(path, comments="#", ndmin=2)


def martin_moyce() -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce (1952) surge-front positions, n^2 = 2, a = 2.25 in, dry bed.

    Returns (T, Z) with T = t sqrt(2 g / a), Z = x / a (x measured from the back wall,
    so Z = 1 at t = 0). Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, as tabulated
    in pypr/pysph ``pysph/examples/db_exp_data.py``. The table starts at T = 0.832.
    """
    return _read_csv_pair("martin_moyce_1952_n2_a2.25in.csv")


def koshizuka_oka() -> tuple[np.ndarray, np.ndarray]:
    """Koshizuka & Oka (1996) surge-front positions of a collapsing column, dry bed.

    Returns (T, Z) with T = t sqrt(2 g / L), Z = x / L, L the column width. Koshizuka &
    Oka (1996), Nucl. Sci. Eng. 123, as tabulated in pypr/pysph
    ``pysph/examples/db_exp_data.py``. (Their column is usually quoted as L = 0.146 m
    wide and 2L high; that number is not part of the shipped data.)
    """
    return _read_csv_pair("koshizuka_oka_1996.csv")


def _gauge_name(name: str) -> str:
    key = str(name).upper()
    if key not in LOBOVSKY_GAUGE_X:
        raise KeyError(f"unknown Lobovsky gauge {name!r}; known: {sorted(LOBOVSKY_GAUGE_X)}")
    return key


@lru_cache(maxsize=None)
def _gauge_sensor(gauge: str, sensor: str) -> tuple[np.ndarray, np.ndarray]:
    data = _read_dat(DAM_BREAK_DIR / f"lobovsky_Fig16_WaterLevels_{gauge}_{sensor}.dat")
    return data[:, 0], data[:, 1]


def lobovsky_gauge_sensors(name: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each sensor's record of a Lobovsky water-level gauge: {sensor index: (T, h/H)}."""
    gauge = _gauge_name(name)
    return {s: tuple(a.copy() for a in _gauge_sensor(gauge, s)) for s in LOBOVSKY_GAUGE_SENSORS[gauge]}


def lobovsky_gauge(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Water level at a Lobovsky et al. (2014) gauge H1..H4, H = 0.3 m.

    Returns (T, h/H) with T = t sqrt(g / H); the gauges stand at x = 0.3, 0.865,
    1.114, 1.3625 m from the back wall (`LOBOVSKY_GAUGE_X`). Where a gauge has two
    sensor records (H2, H3, H4; the files' second number) the result is their
    arithmetic mean on a common time base: the first sensor's times inside the
    overlap of all records, the others linearly interpolated onto them (the shipped
    files share one time base, so this is a plain pointwise mean). Single sensors:
    `lobovsky_gauge_sensors`. Lobovsky et al. (2014), J. Fluids Struct. 48, Fig. 16;
    data as shipped in TNL-Project/TNL-SPH.
    """
    records = list(lobovsky_gauge_sensors(name).values())
    t = records[0][0]
    lo = max(r[0][0] for r in records)
    hi = min(r[0][-1] for r in records)
    t = t[(t >= lo) & (t <= hi)]
    h = np.mean([np.interp(t, rt, rh) for rt, rh in records], axis=0)
    return t.copy(), h


def _sensor_info(sensor: int | str) -> PressureSensorInfo:
    key = str(sensor).upper().removeprefix("P")
    if key not in LOBOVSKY_PRESSURE_SENSORS:
        raise KeyError(
            f"unknown Lobovsky pressure sensor {sensor!r}; known: {list(LOBOVSKY_PRESSURE_SENSORS)}"
        )
    return LOBOVSKY_PRESSURE_SENSORS[key]


def lobovsky_pressure(sensor: int | str) -> tuple[np.ndarray, np.ndarray]:
    """Wall pressure at a Lobovsky et al. (2014) sensor (Fig. 18, peak event 5).

    `sensor` is 1, 2, 3, 4 (heights 0.003, 0.015, 0.03, 0.08 m on the downstream wall,
    x = 1.61 m; also "P1".."P4") or "2L" (see `LOBOVSKY_PRESSURE_SENSORS`). Returns
    (T, p / (rho g H)) with T = t sqrt(g / H), H = 0.3 m, from the decimated copy
    (every 10th row of the 20 kHz record, i.e. 2 kHz): short impact peaks are
    under-sampled there; the full-rate peak is in `lobovsky_pressure_peak`.
    """
    data = _read_dat(_sensor_info(sensor).path)
    return data[:, 0].copy(), data[:, 1].copy()


def lobovsky_pressure_peak(sensor: int | str) -> tuple[float, float]:
    """(T, p / (rho g H)) of the maximum of the full 20 kHz record of a sensor, as
    recorded in the decimated file's header when it was made."""
    path = _sensor_info(sensor).path
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            m = re.match(r"#\s*full-rate peak:\s*T\s*=\s*(\S+),\s*P\s*=\s*(\S+)", line)
            if m:
                return float(m.group(1)), float(m.group(2))
    raise ValueError(f"{path.name}: no '# full-rate peak' header line")
