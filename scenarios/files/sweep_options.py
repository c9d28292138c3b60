"""The options of a sweep file's ``[sweep.options]`` table: post-processing and execution, validated."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

#: Samples of the kept spectrum per case at most (8 bytes each).
MAX_SPECTRUM_BINS = 100_000
#: Natural frequencies a row records at most.
MAX_FREQUENCIES = 200


@dataclass(frozen=True)
class SweepOptions:
    """Post-processing and execution options of a sweep (``[sweep.options]``).

    Attributes
    ----------
    dmf_points : tuple of str or None
        Outputs at which DMF and impact factor are computed; None: every vertical output.
    static : {"crossing", "lumped"}
        Static reference Rs: the largest static response as the train crosses the deck,
        or the whole train's load at the point (thesis §2.3.1.3).
    fft_point : str or None
        Output whose free vibration is transformed; None: the first DMF point.
    histories : tuple of str
        Result channels (`Result.columns` names) kept for every case.
    spectrum_bins : int
        Samples of the kept free-vibration spectrum (0: keep none).
    spectrum_f_max : float or None
        Upper frequency of the kept spectrum [Hz]; None: 1.25 × the base structure's 6th mode.
    superposition : {"auto", "on", "off"}
        Moving-force trains: "auto" and "on" run them on the moving-load fast path (back end
        "modal", the exact modal recursion; "on" requires moving forces), grouping spacing /
        car-count variants per task; "off" runs every case on the sweep's back end.
    span : float or None
        L₁ [m] of Sv = πV/(ω₂L₁) and Lf/L₁; None: the first bay (or the beam) of each case.
    n_frequencies : int
        Natural frequencies recorded per case (f1_hz, f2_hz, ...).
    """

    dmf_points: tuple[str, ...] | None = None
    static: Literal["crossing", "lumped"] = "crossing"
    fft_point: str | None = None
    histories: tuple[str, ...] = ()
    spectrum_bins: int = 200
    spectrum_f_max: float | None = None
    superposition: Literal["auto", "on", "off"] = "auto"
    span: float | None = None
    n_frequencies: int = 6

    def __post_init__(self) -> None:
        if self.static not in ("crossing", "lumped"):
            raise ValueError(f"sweep.options.static must be 'crossing' or 'lumped', got {self.static!r}")
        if self.superposition not in ("auto", "on", "off"):
            raise ValueError(f"sweep.options.superposition must be 'auto', 'on' or 'off', got {self.superposition!r}")
        if isinstance(self.spectrum_bins, bool) or not isinstance(self.spectrum_bins, int) or self.spectrum_bins < 0:
            raise ValueError(f"sweep.options.spectrum_bins must be an integer >= 0, got {self.spectrum_bins!r}")
        if isinstance(self.n_frequencies, bool) or not isinstance(self.n_frequencies, int) or self.n_frequencies < 2:
            raise ValueError(f"sweep.options.n_frequencies must be an integer >= 2, got {self.n_frequencies!r}")
        if self.spectrum_bins > MAX_SPECTRUM_BINS:
            raise ValueError(f"sweep.options.spectrum_bins = {self.spectrum_bins} is more than the {MAX_SPECTRUM_BINS} "
                             f"a case keeps ({self.spectrum_bins * 8 / 2**20:.3g} MiB per case); a free-vibration "
                             "record of n samples has n/2 frequencies: keep at most that many")
        if self.n_frequencies > MAX_FREQUENCIES:
            raise ValueError(f"sweep.options.n_frequencies = {self.n_frequencies} is more than the {MAX_FREQUENCIES} "
                             "columns f1_hz ... a table keeps")
        for key in ("spectrum_f_max", "span"):
            v = getattr(self, key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0):
                raise ValueError(f"sweep.options.{key} must be a number > 0, got {v!r}")
