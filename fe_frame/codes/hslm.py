"""The High Speed Load Model HSLM-A of EN 1991-2 as moving-force trains.

HSLM-A consists of ten "Universal Trains" A1 … A10 (EN 1991-2:2003, §6.4.6.1.1,
Figure 6.12 and Table 6.3; EN 1991-2:2024 Figure 8.12 and Table 8.4). Each has

* two identical power cars (leading and trailing, mirrored) of four axles at
  0, 3, 14 and 17 m;
* two identical end coaches, each with an outer bogie of axle spacing d whose first axle
  lies 3.525 m behind the power car's last axle, the coupling being half-way between;
* N intermediate coaches of length D on articulated (shared) bogies: N + 1 bogies of
  axle spacing d centred at D, 2D, …, (N + 1)D behind the power-car/end-coach coupling;

all axles carrying the same point force P. That makes 2N + 14 axles and a length
from the first to the last axle of 2·(17 + 3.525/2) + (N + 2)·D = 37.525 + (N + 2)·D m.

Sources, checked against each other (tests/fe_frame/codes/test_hslm.py):

1. EN 1991-2:2003 Table 6.3 (N, D, d, P per train) and Figure 6.12 (geometry).
2. A. Andersson (KTH), *BeamDyn* (github.com/addeKTH/BeamDyn), ``trainloads.js``: the
   same table (``HSLMA_TABLE``, quoted as EN 1991-2:2024 Table 8.4) and the axle layout
   above, ported from the KTH MATLAB tool ``TrainLoadHSR.m``. The axle lists built here
   reproduce that code's construction axle by axle.

The HSLM-A table is Table 6.3 of EN 1991-2, not "Table E.1": Annex E, Table E.1
holds the *limits of validity* of HSLM (18 ≤ D ≤ 27 m, P ≤ 170 kN for articulated and
conventional trains, …), not the trains.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame._checks import positive, positive_int
from fe_frame.vehicles.train import Train

# --- EN 1991-2 Figure 6.12: the fixed dimensions of every Universal Train [m] --------------
#: Axles of a power car, from its first axle (3 m bogies, 11 m between bogies).
POWER_CAR_AXLES = (0.0, 3.0, 14.0, 17.0)
#: Distance from the power car's last axle to the end coach's first axle [m].
POWER_CAR_TO_END_COACH = 3.525


@dataclass(frozen=True)
class UniversalTrain:
    """One HSLM-A Universal Train (EN 1991-2 Table 6.3).

    Parameters
    ----------
    name : str
        e.g. "HSLM-A1".
    n_coaches : int
        N, number of intermediate coaches [-].
    coach_length : float
        D, coach length = distance between articulated bogie centres [m].
    bogie_axle_spacing : float
        d, axle spacing within a bogie [m].
    axle_load : float
        P, point force per axle [N].
    """

    name: str
    n_coaches: int
    coach_length: float
    bogie_axle_spacing: float
    axle_load: float

    def __post_init__(self) -> None:
        positive_int(f"{self.name}.n_coaches", self.n_coaches)
        positive(f"{self.name}.coach_length", self.coach_length)
        positive(f"{self.name}.bogie_axle_spacing", self.bogie_axle_spacing)
        positive(f"{self.name}.axle_load", self.axle_load)
        if self.bogie_axle_spacing >= self.coach_length / 2:
            raise ValueError(
                f"{self.name}.bogie_axle_spacing = {self.bogie_axle_spacing} m must be less than half the coach "
                f"length D = {self.coach_length} m (bogies would overlap)"
            )

    @property
    def n_axles(self) -> int:
        """2N + 14 axles."""
        return 2 * self.n_coaches + 14

    @property
    def length(self) -> float:
        """From the first to the last axle [m]: 37.525 + (N + 2)·D."""
        return 2 * (POWER_CAR_AXLES[-1] + POWER_CAR_TO_END_COACH / 2) + (self.n_coaches + 2) * self.coach_length

    def axle_positions(self) -> np.ndarray:
        """Axle positions s behind the first axle [m], ascending, shape (2N + 14,)."""
        d, D = self.bogie_axle_spacing, self.coach_length
        front = np.asarray(POWER_CAR_AXLES)
        coupling = POWER_CAR_AXLES[-1] + POWER_CAR_TO_END_COACH / 2  # power car | end coach
        first_end_coach_axle = POWER_CAR_AXLES[-1] + POWER_CAR_TO_END_COACH
        end_coach = np.array([first_end_coach_axle, first_end_coach_axle + d])
        centres = coupling + D * np.arange(1, self.n_coaches + 2)  # N + 1 articulated bogies
        articulated = np.ravel(np.column_stack([centres - d / 2, centres + d / 2]))
        half = np.concatenate([front, end_coach])
        L = self.length
        return np.concatenate([half, articulated, (L - half)[::-1]])

    def axle_loads(self) -> np.ndarray:
        """Downward axle loads P [N], shape (2N + 14,)."""
        return np.full(self.n_axles, float(self.axle_load))

    def train(self) -> Train:
        """The train as moving forces (`Train.moving_forces`)."""
        return Train.moving_forces(self.axle_loads(), positions=self.axle_positions())


#: EN 1991-2:2003 Table 6.3: (N, D [m], d [m], P [kN]) of HSLM-A1 … A10.
TABLE_6_3: tuple[tuple[int, float, float, float], ...] = (
    (18, 18.0, 2.0, 170.0),
    (17, 19.0, 3.5, 200.0),
    (16, 20.0, 2.0, 180.0),
    (15, 21.0, 3.0, 190.0),
    (14, 22.0, 2.0, 170.0),
    (13, 23.0, 2.0, 180.0),
    (13, 24.0, 2.0, 190.0),
    (12, 25.0, 2.5, 190.0),
    (11, 26.0, 2.0, 210.0),
    (11, 27.0, 2.0, 210.0),
)

#: The ten Universal Trains by name, "HSLM-A1" … "HSLM-A10".
HSLM_A: dict[str, UniversalTrain] = {
    f"HSLM-A{k}": UniversalTrain(f"HSLM-A{k}", N, D, d, P * 1e3) for k, (N, D, d, P) in enumerate(TABLE_6_3, start=1)
}


def hslm_a(number: int) -> UniversalTrain:
    """Universal Train HSLM-A``number`` (1 … 10)."""
    if isinstance(number, bool) or int(number) != number or not 1 <= int(number) <= 10:
        raise ValueError(f"HSLM-A train number must be an integer 1 … 10, got {number!r}")
    return HSLM_A[f"HSLM-A{int(number)}"]


def hslm_trains() -> dict[str, Train]:
    """All ten Universal Trains as moving-force `Train` objects, by name."""
    return {name: ut.train() for name, ut in HSLM_A.items()}
