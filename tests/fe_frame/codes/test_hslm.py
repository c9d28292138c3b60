"""HSLM-A Universal Trains, real trains and user train files.

The HSLM table and layout are checked against a second, independent source: A. Andersson's
BeamDyn (github.com/addeKTH/BeamDyn, ``trainloads.js``: ``HSLMA_TABLE`` and ``hslmA``,
EN 1991-2:2024 Table 8.4 / Figure 8.12, ported from KTH's ``TrainLoadHSR.m``), re-typed
below and rebuilt here with that code's own construction.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fe_frame import HSLM_A, hslm_trains, load_train, real_trains
from fe_frame.codes.hslm import TABLE_6_3, UniversalTrain, hslm_a
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.real_trains import (
    ICE3_CAR,
    MANCHESTER_COACH,
    axle_load_train,
    ice3_train,
    manchester_train,
    static_axle_loads,
)
from fe_frame.vehicles.train import train_matrices
from fe_frame.vehicles.train_file import read_axle_csv, train_from_mapping

#: BeamDyn trainloads.js HSLMA_TABLE: [N, D, dBA, P (kN)] for A1 … A10.
BEAMDYN_TABLE = [
    [18, 18, 2.0, 170], [17, 19, 3.5, 200], [16, 20, 2.0, 180], [15, 21, 3.0, 190],
    [14, 22, 2.0, 170], [13, 23, 2.0, 180], [13, 24, 2.0, 190], [12, 25, 2.5, 190],
    [11, 26, 2.0, 210], [11, 27, 2.0, 210],
]


def beamdyn_axles(k: int) -> np.ndarray:
    """BeamDyn's ``TL.hslmA(k).x``, line by line (power car, end coach, N + 1 articulated
    bogies, end coach, mirrored power car)."""
    N, D, dBA, _ = BEAMDYN_TABLE[k - 1]
    pc = [0, 3, 14, 17]
    c0 = 17 + 3.525 / 2
    xL = [17 + 3.525, 17 + 3.525 + dBA]
    Lt = c0 + (N + 2) * D + 3.525 / 2 + 17
    xT = [Lt - 17 - 3.525 - dBA, Lt - 17 - 3.525]
    x = pc + xL
    for i in range(1, N + 2):
        sb = c0 + i * D
        x += [sb - dBA / 2, sb + dBA / 2]
    x += xT + [Lt - p for p in reversed(pc)]
    return np.asarray(x, dtype=float) - x[0]


def test_table_matches_second_source() -> None:
    assert [list(r) for r in TABLE_6_3] == BEAMDYN_TABLE
    for k, (N, D, d, P) in enumerate(BEAMDYN_TABLE, start=1):
        ut = hslm_a(k)
        assert (ut.n_coaches, ut.coach_length, ut.bogie_axle_spacing, ut.axle_load) == (N, D, d, P * 1e3)


@pytest.mark.parametrize("k", range(1, 11))
def test_axle_lists(k: int) -> None:
    ut = hslm_a(k)
    s = ut.axle_positions()
    N, D, d = ut.n_coaches, ut.coach_length, ut.bogie_axle_spacing
    # Same axles as the second source, to rounding.
    np.testing.assert_allclose(s, beamdyn_axles(k), atol=1e-12)
    # Count 2N + 14 and length 2·(17 + 3.525/2) + (N + 2)·D (EN 1991-2 Figure 6.12).
    assert s.size == 2 * N + 14 == ut.n_axles
    assert s[-1] == pytest.approx(37.525 + (N + 2) * D, abs=1e-12) == ut.length
    # Symmetric front to back; power cars 3-11-3 m; articulated bogies every D with spacing d.
    np.testing.assert_allclose(s, s[-1] - s[::-1], atol=1e-12)
    np.testing.assert_allclose(np.diff(s[:4]), [3.0, 11.0, 3.0])
    bogies = s[6:-6].reshape(-1, 2)
    assert bogies.shape[0] == N + 1
    np.testing.assert_allclose(np.diff(bogies, axis=1), d)
    np.testing.assert_allclose(np.diff(bogies.mean(axis=1)), D)
    # As a Train: moving forces at those positions, total load (2N + 14)·P, all under 400 m (Annex E).
    tm = train_matrices(ut.train())
    np.testing.assert_allclose(tm.wheel_s, s)
    assert tm.static_loads.sum() == pytest.approx(ut.n_axles * ut.axle_load)
    assert s[-1] < 400.0


def test_names_and_errors() -> None:
    assert list(hslm_trains()) == [f"HSLM-A{k}" for k in range(1, 11)]
    assert HSLM_A["HSLM-A10"] is hslm_a(10)
    with pytest.raises(ValueError, match="1 … 10, got 11"):
        hslm_a(11)
    with pytest.raises(ValueError, match="bogie_axle_spacing = 12"):
        UniversalTrain("X", 10, 20.0, 12.0, 170e3)
    with pytest.raises(ValueError, match="X.axle_load"):
        UniversalTrain("X", 10, 20.0, 2.0, -1.0)


def test_real_trains() -> None:
    ice = ice3_train()
    assert len(ice.vehicles) == 8 and train_matrices(ice).n_w == 32
    # Intermediate car 24.775 m long (17.375 m between bogies + 2 × 3.7 m), as the source.
    assert ICE3_CAR.length == pytest.approx(24.775)
    s, P = static_axle_loads(ice)
    # Static load per axle of a car = (wheelset + half a bogie + a quarter of the body)·g.
    assert P[0] == pytest.approx((1800 + 3500 / 2 + 47800 / 4) * GRAVITY)
    assert P.sum() == pytest.approx((6 * 47800 + 2 * 41200 + 8 * (2 * 3500 + 4 * 1800)) * GRAVITY)
    # The axle-load version has the same loads at the same relative positions.
    s2, P2 = static_axle_loads(axle_load_train(ice))
    np.testing.assert_allclose(s2, s - s[0])
    np.testing.assert_allclose(P2, P)
    man = manchester_train(3)
    assert MANCHESTER_COACH.length == pytest.approx(25.0)
    assert static_axle_loads(man)[1].sum() == pytest.approx(3 * (32000 + 2 * 2615 + 4 * 1813) * GRAVITY)
    assert set(real_trains()) == {"ICE3-coaches", "ICE3-axle-loads", "Manchester-8-coaches", "Manchester-8-axle-loads"}
    with pytest.raises(ValueError, match="ICE 3 units must be 1 or 2"):
        ice3_train(3)


def test_user_train_csv(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    f.write_text("s,P_kN\n3.0,200\n0.0,170\n17.0,170\n")
    name, train = load_train(f)
    assert name == "t"
    tm = train_matrices(train)
    np.testing.assert_allclose(tm.wheel_s, [0.0, 3.0, 17.0])
    np.testing.assert_allclose(tm.static_loads, [170e3, 200e3, 170e3])
    bad = tmp_path / "bad.csv"
    bad.write_text("s,P\n0.0,170e3\n2.0,-5\n")
    with pytest.raises(ValueError, match=r"row 3, column 'P' must lie in \(0, 1e\+07\] \[N\], got -5.0"):
        read_axle_csv(bad)
    bad.write_text("x,P\n0,1\n")
    with pytest.raises(ValueError, match="must name columns 's' and 'P'"):
        read_axle_csv(bad)


def test_user_train_toml(tmp_path: Path) -> None:
    """A TOML train file is a table in the train language of a scenario's [train]."""
    f = tmp_path / "t.toml"
    f.write_text('name = "two"\npositions = [0.0, 2.5]\nloads = [1.5e5, 1.6e5]\n')
    name, train = load_train(f)
    assert name == "two" and train_matrices(train).static_loads.tolist() == [1.5e5, 1.6e5]
    coaches = {"vehicles": [{"type": "BogieCoach", "count": 2, "mv": 32000.0, "Jv": 1.97e6, "mb": 2615.0,
                             "Jb": 1476.0, "mw": 1813.0, "kp": 2.4e6, "cp": 8e3, "ks": 8.6e5, "cs": 4e4,
                             "d1": 9.5, "d2": 9.5, "Lb": 1.28, "Ld": 3.0}]}
    t = train_from_mapping(coaches, where="")
    assert len(t.vehicles) == 2 and t.vehicles[0] == MANCHESTER_COACH
    with pytest.raises(ValueError, match="unknown key 'speed'"):
        train_from_mapping({"loads": [1.0], "speed": 3}, where="")
    with pytest.raises(ValueError, match=r"vehicles\[0\].type must be one of"):
        train_from_mapping({"vehicles": [{"type": "Tram"}]}, where="")
    f.write_text("positions = [0.0, 1.0]\nloads = [1.0]\n")
    with pytest.raises(ValueError, match="t.toml: 1 loads but 2 positions"):
        load_train(f)
    f.write_text("s = [0.0]\nP = [1.0e5]\n")  # the former train-file keys are named with their new names
    with pytest.raises(ValueError, match="t.toml: unknown key 's' in the train file .the train language calls it "
                                         "positions"):
        load_train(f)
