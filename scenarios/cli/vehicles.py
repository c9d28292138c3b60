"""vsi vehicles: the named vehicles and trains a scenario or ``vsi check`` can use.

Three lists: the thesis vehicles a scenario file names in ``[train] vehicle = NAME`` (or
``vehicles = [...]``); the ten Universal Trains HSLM-A1 … A10 of EN 1991-2 Table 6.3
(``vsi check --trains hslm``); and the real trains ``vsi check --train NAME`` accepts, as
10-DOF coach strings and as their axle loads.
"""

from __future__ import annotations

import argparse

import numpy as np

HELP = "list the named vehicles, the HSLM-A trains and the real trains"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi vehicles`` (none)."""


def lines() -> list[str]:
    """The three lists as console lines."""
    from fe_frame.codes.hslm import HSLM_A
    from fe_frame.vehicles.library import VEHICLE_NAMES, describe_vehicle
    from fe_frame.vehicles.real_trains import real_trains
    from fe_frame.vehicles.train import train_matrices

    out = ["vehicles for a scenario's [train] vehicle = NAME (thesis Tables 3.1–3.3, 4.2, §5.1):"]
    width = max(map(len, VEHICLE_NAMES))
    out += [f"  {n:<{width}}  {describe_vehicle(n)}" for n in VEHICLE_NAMES]
    out.append("")
    out.append("EN 1991-2 Table 6.3 Universal Trains (vsi check --trains hslm), moving axle loads:")
    out.append(f"  {'name':<9} {'N coaches':>9} {'D [m]':>6} {'d [m]':>6} {'P [kN]':>7} {'axles':>6} "
               f"{'length [m]':>11}")
    for name, u in HSLM_A.items():
        out.append(f"  {name:<9} {u.n_coaches:>9} {u.coach_length:>6.1f} {u.bogie_axle_spacing:>6.1f} "
                   f"{u.axle_load / 1e3:>7.0f} {u.n_axles:>6} {u.length:>11.2f}")
    out.append("")
    out.append("real trains (vsi check --train NAME; Goicolea 2014, Iwnicki 1998 via TTB-2D):")
    trains = real_trains()
    width = max(map(len, trains))
    out.append(f"  {'name':<{width}} {'vehicles':>8} {'axles':>6} {'length [m]':>11} {'total load [kN]':>16}")
    for name, train in trains.items():
        tm = train_matrices(train)
        axles = np.unique(np.round(tm.wheel_s, 9)).size
        out.append(f"  {name:<{width}} {len(train.vehicles):>8} {axles:>6} {float(np.ptp(tm.wheel_s)):>11.2f} "
                   f"{float(np.sum(tm.static_loads)) / 1e3:>16.0f}")
    out.append("  (length: first to last axle)")
    return out


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi vehicles``; returns the exit code."""
    print("\n".join(lines()))
    return 0
