"""Maps of a sweep table: DMF curves over speed, 2-D contour maps, 3-D surfaces, spectra over speed.

Every function takes the gridded table (`scenarios.sweep.table.read_table`, an
``xarray.Dataset`` with one dimension per axis) and writes one PNG. Where the table has
more axes than a plot, the other axes are held at the grid cell of the largest value of
the plotted quantity, and the title says so.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fe_frame.codes.en1990 import COMFORT_LEVELS  # noqa: E402
from fe_frame.io_safety import save_figure
from scenarios.plotting.styles import line_style  # noqa: E402

#: Axis labels with units.
LABELS = {
    "speed": "speed V [m/s]", "speed_kmh": "speed V [km/h]", "spacing": "Lf / L₁ [-]", "cars": "number of cars",
    "crack_point": "crack at point",
    "crack_deck_x": "crack position on the deck [m]", "crack_member": "cracked member",
    "crack_position": "crack position on its member [m]", "crack_depth": "crack depth a/h [-]",
    "bays": "bays", "storeys": "storeys", "n_modes": "modes kept", "dt": "time step [s]", "zeta": "damping ratio ζ",
    "free_vibration": "free vibration [s]",
}


def _label(name: str) -> str:
    return LABELS.get(name, name)


def quantity_label(z: str) -> str:
    """A table column in words with the unit it is drawn in (`display_unit`), e.g. "bay1_mid.dmf" ->
    "dynamic magnification factor at bay1_mid [-]", "p1.displacement" -> "peak |displacement| of p1 [mm]"."""
    from scenarios.sweep.cf_attrs import cf_attrs

    name = cf_attrs(z)["long_name"].split(", signed")[0]
    unit = display_unit(z)[1]
    return f"{name} [{unit}]" if unit else name


def short_label(z: str) -> str:
    """An axis label for a column: its kind and unit, e.g. "DMF [-]", "peak |displacement| [mm]"."""
    scale, unit = display_unit(z)
    head, _, tail = z.rpartition(".")
    words = {"dmf": "DMF", "impact_factor": "impact factor", "static_m": "static response Rs",
             "frequency_hz": "frequency", "amplitude": "amplitude"}
    if tail in ("displacement", "velocity", "acceleration"):
        what = f"peak |{tail}|"
    else:
        what = words.get(tail, z)
    return f"{what} [{unit}]" if unit else what


def display_unit(z: str) -> tuple[float, str]:
    """(factor, unit) a column is drawn in: metres as millimetres, "1" as "-", other units as they are."""
    from scenarios.sweep.cf_attrs import cf_attrs

    units = cf_attrs(z).get("units")
    if units == "m":
        return 1e3, "mm"
    return 1.0, {"1": "-", None: ""}.get(units, str(units).replace("^2", "²"))


def break_gaps(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``x``, ``y`` with a NaN inserted where x jumps by more than 1.5 × its median step.

    A line drawn straight across an unsampled stretch of an axis (a list of speeds with a
    hole) would show a response nobody computed; the NaN breaks it there.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 3:
        return x, y
    step = np.diff(x)
    gaps = np.flatnonzero(np.abs(step) > 1.5 * np.median(np.abs(step))) + 1
    return np.insert(x, gaps, np.nan), np.insert(y, gaps, np.nan)


def axes_of(ds: Any) -> list[str]:
    """The sweep axes of a table (its dimensions but the spectrum's frequency)."""
    if "axes" in ds.attrs:
        return [a for a in json.loads(ds.attrs["axes"]) if a in ds.dims]
    return [d for d in ds.dims if d not in ("frequency", "case")]


def _coord(ds: Any, name: str) -> np.ndarray:
    """Coordinate values for plotting; spacing is shown as Lf/L₁ (the thesis's L)."""
    v = np.asarray(ds[name].values)
    if name == "spacing" and "span_m" in ds:
        span = float(np.nanmean(np.asarray(ds["span_m"].values, dtype=float)))
        if np.isfinite(span) and span > 0:
            return v.astype(float) / span
    return v


def slice_at_max(ds: Any, z: str, keep: list[str]) -> tuple[Any, str]:
    """``ds[z]`` with every axis but ``keep`` held at the cell of max ``z``; and a description of the hold."""
    da = ds[z]
    others = [d for d in da.dims if d not in keep]
    if not others:
        return da, ""
    vals = np.asarray(da.values, dtype=float)
    if np.all(np.isnan(vals)):
        at = {d: 0 for d in others}
    else:
        idx = np.unravel_index(int(np.nanargmax(vals)), vals.shape)
        at = {d: int(idx[da.dims.index(d)]) for d in others}
    sub = da.isel(at)
    held = ", ".join(f"{_label(d)} = {ds[d].values[i]}" for d, i in at.items())
    return sub, f"\n(at the maximum: {held})"


def _finish(fig: Any, path: Path) -> Path:
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def plot_curves(ds: Any, z: str, path: str | Path, *, x: str = "speed", max_lines: int = 8,
                marks: dict[str, list[float]] | None = None) -> Path:
    """``z`` over axis ``x``, one line per value of the next axis (at most ``max_lines``).

    ``marks`` maps a legend label to x positions drawn as vertical lines (e.g. the
    critical speeds f·Lf/k and the cancellation speeds).
    """
    path = Path(path)
    axes = [a for a in axes_of(ds) if a != x]
    line_axis = next((a for a in axes if ds.sizes[a] > 1), None)
    keep = [x] + ([line_axis] if line_axis else [])
    da, held = slice_at_max(ds, z, keep)
    fig, ax = plt.subplots(figsize=(10, 5), constrained_layout=True)
    xs = _coord(ds, x)
    factor = display_unit(z)[0]
    if line_axis is None:
        ax.plot(*break_gaps(xs, da.values * factor), marker="o", ms=3, lw=1.2, label=quantity_label(z),
                **line_style(0))
    else:
        vals = _coord(ds, line_axis)
        pick = np.unique(np.linspace(0, vals.size - 1, min(max_lines, vals.size)).round().astype(int))
        for k, i in enumerate(pick):
            y = np.asarray(da.isel({line_axis: int(i)}).transpose(x).values, dtype=float) * factor
            v = vals[i]
            ax.plot(*break_gaps(xs, y), marker="o", ms=2.5, lw=1.1, **line_style(k),
                    label=f"{_label(line_axis)} = {v:.3g}" if isinstance(v, float) else f"{_label(line_axis)} = {v}")
    styles = iter([("tab:red", "--"), ("tab:green", ":"), ("tab:purple", "-.")])
    for label, xv in (marks or {}).items():
        color, ls = next(styles, ("0.4", "--"))
        shown = [v for v in xv if np.isfinite(v) and xs.min() <= v <= xs.max()]
        for j, v in enumerate(shown):
            ax.axvline(v, color=color, ls=ls, lw=1.0, label=label if j == 0 else None)
    ax.set_xlabel(_label(x))
    ax.set_ylabel(quantity_label(z))
    ax.grid(alpha=0.3)
    _legend_beside(ax)
    ax.set_title(f"{quantity_label(z)} over {_label(x)}{held}", fontsize=10)
    return _finish(fig, path)


def _grid(ds: Any, z: str, x: str, y: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    da, held = slice_at_max(ds, z, [x, y])
    Z = np.asarray(da.transpose(y, x).values, dtype=float)
    xv, yv = _coord(ds, x), _coord(ds, y)
    if not np.issubdtype(np.asarray(yv).dtype, np.number):
        yv = np.arange(len(yv))
    if not np.issubdtype(np.asarray(xv).dtype, np.number):
        xv = np.arange(len(xv))
    X, Y = np.meshgrid(np.asarray(xv, dtype=float), np.asarray(yv, dtype=float))
    return X, Y, Z, held


#: A map with fewer samples than this along an axis is drawn cell by cell: contours through so few
#: samples are the triangles of the interpolation, not the response.
MIN_CONTOUR_SAMPLES = 8


def _legend_beside(ax: Any, **kw: Any) -> None:
    """The legend to the right of the axes, off the data."""
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def _range(Z: np.ndarray) -> tuple[float, float]:
    finite = Z[np.isfinite(Z)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    return (lo, hi) if hi > lo else (lo - 0.5, hi + 0.5)


def _mark_max(ax: Any, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> str:
    """A star at the largest cell, never clipped by the axes; returns its description for the title."""
    if not np.any(np.isfinite(Z)):
        return ""
    k = np.unravel_index(int(np.nanargmax(Z)), Z.shape)
    ax.plot(X[k], Y[k], "*", color="r", mec="w", ms=15, clip_on=False, zorder=5)
    return f"; red star: max {Z[k]:.4g} at ({X[k]:.4g}, {Y[k]:.4g})"


def plot_map(ds: Any, z: str, path: str | Path, *, x: str = "speed", y: str = "spacing", levels: int = 20) -> Path:
    """Map of ``z`` over axes ``x`` × ``y`` with its maximum marked, the colour bar spanning the data's range.

    Filled contours on grids of at least `MIN_CONTOUR_SAMPLES` samples per axis, else one cell per case.
    """
    path = Path(path)
    X, Y, Z, held = _grid(ds, z, x, y)
    Z = Z * display_unit(z)[0]
    lo, hi = _range(Z)
    fig, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
    if min(Z.shape) >= MIN_CONTOUR_SAMPLES:
        cs = ax.contourf(X, Y, Z, levels=np.linspace(lo, hi, levels + 1), cmap="viridis")
        ax.contour(X, Y, Z, levels=cs.levels, colors="k", linewidths=0.3, alpha=0.5)
    else:
        cs = ax.pcolormesh(X, Y, Z, cmap="viridis", shading="nearest", vmin=lo, vmax=hi)
        for axis, values in ((ax.xaxis, X[0]), (ax.yaxis, Y[:, 0])):  # ticks at the cases, not past them
            if values.size < MIN_CONTOUR_SAMPLES:
                axis.set_ticks(values)
    fig.colorbar(cs, ax=ax, label=quantity_label(z))
    star = _mark_max(ax, X, Y, Z)
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    ax.set_title(f"{quantity_label(z)}{star}{held}", fontsize=10)
    return _finish(fig, path)


def _refined(X: np.ndarray, Y: np.ndarray, Z: np.ndarray, n: int = 8) -> tuple[np.ndarray, ...]:
    """The bilinear interpolation of the grid ``Z`` (ny, nx) on ``n`` subdivisions of every cell."""
    xs, ys = X[0], Y[:, 0]
    fx = np.interp(np.linspace(0, xs.size - 1, n * (xs.size - 1) + 1), np.arange(xs.size), np.arange(xs.size))
    fy = np.interp(np.linspace(0, ys.size - 1, n * (ys.size - 1) + 1), np.arange(ys.size), np.arange(ys.size))
    ix, iy = np.minimum(fx.astype(int), xs.size - 2), np.minimum(fy.astype(int), ys.size - 2)
    tx, ty = fx - ix, fy - iy
    Zx = Z[:, ix] * (1 - tx) + Z[:, ix + 1] * tx
    Zf = Zx[iy] * (1 - ty)[:, None] + Zx[iy + 1] * ty[:, None]
    xf = xs[ix] * (1 - tx) + xs[ix + 1] * tx
    yf = ys[iy] * (1 - ty) + ys[iy + 1] * ty
    Xf, Yf = np.meshgrid(xf, yf)
    return Xf, Yf, Zf


def draw_surface(fig: Any, ax: Any, X: np.ndarray, Y: np.ndarray, Z: np.ndarray, cmap: str, label: str) -> Any:
    """A 3-D surface whose facet colours are the colour bar's: each facet of the grid refined eightfold
    (bilinearly) is coloured by its mean, on a colour bar spanning the data's range; returns the bar."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    norm = Normalize(*_range(Z))
    if min(Z.shape) >= 2:
        X, Y, Z = _refined(X, Y, Z)
    facets = 0.25 * (Z[:-1, :-1] + Z[1:, :-1] + Z[:-1, 1:] + Z[1:, 1:]) if min(Z.shape) >= 2 else Z
    colours = np.zeros(Z.shape + (4,))
    colours[: facets.shape[0], : facets.shape[1]] = colormaps[cmap](norm(np.nan_to_num(facets, nan=norm.vmin)))
    ax.plot_surface(X, Y, np.ma.masked_invalid(Z), facecolors=colours, rstride=1, cstride=1, linewidth=0,
                    antialiased=False, shade=False)
    ax.ticklabel_format(axis="z", style="plain", useOffset=False)  # no offset text to collide with the label
    ax.set_zlabel(label, labelpad=8)
    return fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.6, pad=0.08, label=label)


def plot_surface(ds: Any, z: str, path: str | Path, *, x: str = "speed", y: str = "spacing") -> Path:
    """3-D surface of ``z`` over ``x`` × ``y`` (the thesis's Sv–L–DMF and V–crack–DMF views)."""
    path = Path(path)
    X, Y, Z, held = _grid(ds, z, x, y)
    fig = plt.figure(figsize=(10, 7), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    draw_surface(fig, ax, X, Y, Z * display_unit(z)[0], "viridis", short_label(z))
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    ax.view_init(elev=28, azim=-125)
    ax.set_title(f"{quantity_label(z)}{held}", fontsize=10)
    return _finish(fig, path)


def plot_spectrum_map(ds: Any, path: str | Path, *, x: str = "speed", surface: bool = False,
                      mode_frequencies: np.ndarray | None = None) -> Path:
    """Free-vibration amplitude over ``x`` × frequency (contour map, or 3-D surface if ``surface``).

    ``mode_frequencies`` [Hz] are drawn as dashed lines (the structure's modes).
    """
    path = Path(path)
    da, held = slice_at_max(ds, "spectrum", [x, "frequency"])
    A = np.asarray(da.transpose("frequency", x).values, dtype=float) * 1e3  # [mm], as the case spectrum
    f = np.asarray(ds["frequency"].values, dtype=float)
    xv = np.asarray(_coord(ds, x), dtype=float)
    X, F = np.meshgrid(xv, f)
    if surface:
        fig = plt.figure(figsize=(10, 7), constrained_layout=True)
        ax = fig.add_subplot(projection="3d")
        draw_surface(fig, ax, X, F, A, "magma", "amplitude [mm]")
        ax.view_init(elev=35, azim=-120)
    else:
        fig, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
        cs = ax.pcolormesh(X, F, A, cmap="magma", shading="nearest", vmin=_range(A)[0], vmax=_range(A)[1])
        fig.colorbar(cs, ax=ax, label="amplitude [mm]")
        for j, fm in enumerate(mode_frequencies if mode_frequencies is not None else []):
            if f.min() <= fm <= f.max():
                ax.axhline(fm, color="w", ls="--", lw=0.8, alpha=0.8)
                ax.text(xv.max(), fm, f" mode {j + 1}", color="w", fontsize=8, va="bottom", ha="right")
    ax.set_xlabel(_label(x))
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(f"free-vibration amplitude spectrum [mm]{held}", fontsize=10)
    return _finish(fig, path)


def plot_mean_dmf(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Mean DMF over speeds (eq. 2.19) against Lf/L₁, with the suppression ratios L₁/Lf = i − ½ (eq. 2.18)."""
    path = Path(path)
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    by_point: dict[str, list[tuple[float, float]]] = {}
    for r in rows:
        by_point.setdefault(str(r["point"]), []).append((float(r["Lf_over_L"]), float(r["mean_dmf"])))
    for p, pts in by_point.items():
        pts.sort()
        ax.plot([a for a, _ in pts], [b for _, b in pts], "-o", ms=3, label=p)
    lo, hi = ax.get_xlim()
    for i in range(1, 6):
        r = 1.0 / (i - 0.5)
        if lo <= r <= hi:
            ax.axvline(r, color="tab:red", ls=":", lw=1.0)
            ax.text(r, ax.get_ylim()[1], f" L₁/Lf = {i - 0.5}", color="tab:red", fontsize=8, va="top", rotation=90)
    ax.set_xlabel(_label("spacing"))
    ax.set_ylabel("mean DMF over speeds [-]")
    ax.set_title("mean DMF (eq. 2.19); dotted: suppression spacings of eq. 2.18")
    ax.grid(alpha=0.3)
    _legend_beside(ax)
    return _finish(fig, path)


def plot_comfort(ds: Any, path: str | Path, *, x: str = "speed") -> Path:
    """Largest car-body vertical acceleration over ``x`` with the EN 1990 A2 comfort bands."""
    path = Path(path)
    da, held = slice_at_max(ds, "comfort.a_max_m_s2", [x])
    xs = np.asarray(_coord(ds, x), dtype=float)
    y = np.asarray(da.values, dtype=float)
    fig, ax = plt.subplots(figsize=(9, 5), constrained_layout=True)
    colors = ("#d9f0d3", "#fff7bc", "#fee0b6")
    lo = 0.0
    for (limit, level), c in zip(COMFORT_LEVELS, colors):
        ax.axhspan(lo, limit, color=c, zorder=0)
        ax.text(xs.max(), limit, f"{level} ≤ {limit} m/s² ", fontsize=8, va="top", ha="right")
        lo = limit
    ymax = max(np.nanmax(y) * 1.1 if np.any(np.isfinite(y)) else 0.0, 2.2)
    ax.axhspan(COMFORT_LEVELS[-1][0], ymax, color="#f4a582", zorder=0)
    # Band names inside at the right, the legend beside the axes: neither hides the data.
    ax.text(xs.max(), ymax, f"not acceptable > {COMFORT_LEVELS[-1][0]} m/s² ", fontsize=8, va="top", ha="right")
    ax.plot(*break_gaps(xs, y), "k-o", ms=3, lw=1.2, label="max |car-body acceleration|")
    ax.set_ylim(0, ymax)
    ax.set_xlabel(_label(x))
    ax.set_ylabel("car-body vertical acceleration [m/s²]")
    ax.set_title(f"passenger comfort, EN 1990 A2: car-body vertical acceleration [m/s²]{held}", fontsize=10)
    _legend_beside(ax)
    return _finish(fig, path)


def plot_stored_histories(series: list[tuple[str, np.ndarray, dict[str, np.ndarray], float]],
                          path: str | Path) -> Path:
    """Kept history channels of a few cases over time t [s] (shaded: free vibration after the first t_f).

    ``series``: (label, t [s], {channel: values}, t_f [s]) per case.
    """
    path = Path(path)
    channels = sorted({c for _, _, ch, _ in series for c in ch})
    fig, axes = plt.subplots(len(channels), 1, figsize=(10, 3.2 * len(channels)), squeeze=False,
                             constrained_layout=True)
    from fe_frame.result_tables import column_unit

    tmax, tf_min = 0.0, np.inf
    for k, (label, t, ch, tf) in enumerate(series):
        tmax = max(tmax, float(t.max()))
        tf_min = min(tf_min, tf) if tf > 0 else tf_min
        for ax, c in zip(axes[:, 0], channels):
            if c in ch:
                unit = column_unit(c).replace("^2", "²")
                scale, unit = (1e3, "mm") if unit == "m" else (1.0, unit)
                ax.plot(t, ch[c] * scale, lw=1.0, label=f"{label} (t_f = {tf:.3g} s)", **line_style(k))
                head, _, q = c.rpartition(".")
                ax.set_ylabel(f"{q} of {head} [{unit}]")
    for ax in axes[:, 0]:
        if np.isfinite(tf_min) and tf_min < tmax:
            ax.axvspan(tf_min, tmax, color="0.92", zorder=0)
        ax.grid(alpha=0.3)
        _legend_beside(ax)
    axes[-1, 0].set_xlabel("time t [s]   (shaded after t_f, when the last axle leaves the deck: free vibration)")
    return _finish(fig, path)
