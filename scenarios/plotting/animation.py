"""An animated GIF of a train crossing the deformed frame, deflections scaled to be seen.

A `Result` carries the histories of its output points only, so the deformed shape is
rebuilt from output points requested along every member: horizontal and vertical
displacement at the nodes and element midpoints (`shape_points`). The run is the
scenario's own with these points added; joined by straight lines they draw the frame.
Wheels ride on the deformed deck; car bodies are boxes over their wheels lifted by
their (scaled) bounce; moving forces are arrows; every crack is an orange cross that moves
with the deformed member, named with its depth in the legend.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from fe_frame.fem.model import StructureModel  # noqa: E402
from fe_frame.fem.points import OutputPoint  # noqa: E402
from fe_frame.io_safety import check_target, write_by_name
from fe_frame.results import Result  # noqa: E402
from fe_frame.scenario import Scenario  # noqa: E402

#: Largest drawn deflection as a fraction of the frame's larger extent (when not given).
DEFAULT_DEFLECTION = 0.08

_PREFIX = "_shape"


def shape_points(model: StructureModel) -> tuple[OutputPoint, ...]:
    """Horizontal and vertical output points at the nodes and element midpoints of every member.

    Named ``_shape.m<member>.<j>.h`` / ``.v``; member m has 2·n_elements + 1 samples.
    """
    pts = []
    for m, member in enumerate(model.mesh.members):
        n = 2 * len(member.elements) + 1
        for j, xi in enumerate(np.linspace(0.0, 1.0, n)):
            for d, tag in (("horizontal", "h"), ("vertical", "v")):
                pts.append(OutputPoint(f"{_PREFIX}.m{m}.{j}.{tag}", direction=d, member=m, xi=float(xi)))
    return tuple(pts)


def with_shape_points(scenario: Scenario, model: StructureModel) -> Scenario:
    """``scenario`` also recording `shape_points` (its own outputs kept, names must not clash)."""
    return replace(scenario, outputs=tuple(scenario.outputs) + shape_points(model))


def member_histories(model: StructureModel, result: Result) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per member: undeformed sample positions (n, 2) [m] and displacements u_x, u_y (n, n_t) [m]."""
    out = []
    for m, member in enumerate(model.mesh.members):
        n = 2 * len(member.elements) + 1
        xi = np.linspace(0.0, 1.0, n)[:, None]
        xy = (1 - xi) * np.asarray(member.start) + xi * np.asarray(member.end)
        ux = np.vstack([result.point(f"{_PREFIX}.m{m}.{j}.h") for j in range(n)])
        uy = np.vstack([result.point(f"{_PREFIX}.m{m}.{j}.v") for j in range(n)])
        out.append((xy, ux, uy))
    return out


def crack_marks(model: StructureModel) -> list[tuple[int, float, float]]:
    """(member, position along it as a fraction of its length, depth a/h) of every crack of the mesh."""
    out = []
    for e, cracks in model.mesh.cracks.items():
        m = int(model.mesh.element_member[e])
        elements = model.mesh.members[m].elements
        for c in cracks:
            out.append((m, (elements.index(e) + c.xi) / len(elements), c.depth_ratio))
    return out


def animate_crossing(
    scenario: Scenario,
    path: str | Path,
    *,
    backend: str = "reference",
    frames: int = 80,
    fps: int = 12,
    deflection: float | None = None,
    model: StructureModel | None = None,
    progress: bool = False,
) -> Path:
    """Run ``scenario`` with shape points and write the crossing as a GIF.

    Parameters
    ----------
    scenario : Scenario
    path : str or Path
        GIF file to write.
    backend : str
        "reference" or "exudyn" (via `scenarios.sweep.case.simulate_case`).
    frames : int
        Frames drawn, evenly spread over the run (forced and free vibration).
    fps : int
        Frames per second of the GIF.
    deflection : float, optional
        Displacement scale factor [-]; default: the largest deflection drawn as
        `DEFAULT_DEFLECTION` of the frame's larger extent.
    model : StructureModel, optional
        The scenario's structure model (built if None).
    progress : bool
        A progress bar over the frames written (stderr): drawing them is the slow part.

    Returns
    -------
    Path
    """
    from scenarios.sweep.case import simulate_case, structure_model

    if frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames!r}")
    path = check_target(Path(path))  # refused before the run, not after it
    model = model or structure_model(scenario.structure, scenario.damping)
    result = simulate_case(with_shape_points(scenario, model), backend)
    members = member_histories(model, result)
    nodes = model.mesh.nodes
    extent = float(max(np.ptp(nodes[:, 0]), np.ptp(nodes[:, 1]), 1e-9))
    umax = max(float(np.max(np.hypot(ux, uy))) for _, ux, uy in members)
    scale = deflection if deflection is not None else (DEFAULT_DEFLECTION * extent / umax if umax > 0 else 1.0)

    # Deck deflection profile from the deck members' vertical samples (for wheels and cars).
    deck_y = float(nodes[model.mesh.elements[model.deck.elements[0], 0], 1])
    x0 = float(nodes[model.mesh.elements[model.deck.elements[0], 0], 0])
    deck_members = sorted({int(model.mesh.element_member[e]) for e in model.deck.elements})
    dx = np.concatenate([members[m][0][:, 0] - x0 for m in deck_members])
    dy = np.vstack([members[m][2] for m in deck_members])
    order = np.argsort(dx, kind="stable")
    dx, dy = dx[order], dy[order]
    L = model.deck.length

    cars: dict[str, list[int]] = {}
    for i, w in enumerate(result.wheel_names):
        cars.setdefault(w.split(".")[0], []).append(i)
    body_y = {n.split(".")[0]: k for k, n in enumerate(result.vehicle_dof_names) if n.endswith(".body.y")}
    forces = len(result.vehicle_dof_names) == 0
    box_h = 0.05 * extent

    width = L + 0.7 * extent
    height = float(np.ptp(nodes[:, 1])) + 3 * box_h + 0.3 * extent
    fig, ax = plt.subplots(figsize=(9, float(np.clip(9 * height / width, 3.0, 7.0)) + 0.6), dpi=80,
                           constrained_layout=True)
    for xy, _, _ in members:
        ax.plot(xy[:, 0], xy[:, 1], color="0.8", lw=1.0, zorder=1)
    lines = [ax.plot([], [], color="tab:blue", lw=2.2, zorder=2)[0] for _ in members]
    (wheels,) = ax.plot([], [], "o", color="k", ms=4, zorder=4)
    boxes = [ax.add_patch(plt.Rectangle((0, 0), 0, 0, fc="tab:orange", ec="k", alpha=0.85, zorder=3))
             for _ in cars] if not forces else []
    arrows: list = []
    cracks = crack_marks(model)
    crack_dots = [ax.plot([], [], "X", color="#e67e22", mec="k", mew=0.6, ms=9, zorder=6,
                          label=f"crack, member {m}, a/h = {d:g}")[0] for m, _, d in cracks]
    if cracks:
        fig.legend(handles=crack_dots, loc="outside lower center", fontsize=7, ncol=min(len(cracks), 3), frameon=False)
    ax.set_xlim(x0 - 0.35 * extent, x0 + L + 0.35 * extent)
    ax.set_ylim(nodes[:, 1].min() - 0.15 * extent, deck_y + 3 * box_h + 0.15 * extent)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = ax.set_title("")
    steps = np.unique(np.linspace(0, result.t.size - 1, frames).round().astype(int))

    def deck_at(x: np.ndarray, n: int) -> np.ndarray:
        on = (x >= 0) & (x <= L)
        return np.where(on, np.interp(x, dx, dy[:, n]), 0.0)

    def draw(k: int):  # noqa: ANN202
        n = int(steps[k])
        for line, (xy, ux, uy) in zip(lines, members):
            line.set_data(xy[:, 0] + scale * ux[:, n], xy[:, 1] + scale * uy[:, n])
        wx = result.wheel_x[:, n]
        wy = deck_y + scale * deck_at(wx, n)
        wheels.set_data(x0 + wx, wy)
        for a in arrows:
            a.remove()
        arrows.clear()
        if forces:
            for x, y in zip(wx, wy):
                if -0.3 * extent <= x <= L + 0.3 * extent:
                    arrows.append(ax.annotate("", xy=(x0 + x, y), xytext=(x0 + x, y + 2 * box_h),
                                              arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5}))
        else:
            for box, (car, idx) in zip(boxes, cars.items()):
                xs = wx[idx]
                lift = scale * result.vehicle_displacement[body_y[car], n] if car in body_y else 0.0
                base = float(np.mean(wy[idx])) + 0.5 * box_h + lift
                box.set_bounds(x0 + xs.min() - 0.02 * extent, base, float(np.ptp(xs)) + 0.04 * extent, box_h)
        for dot, (m, frac, _) in zip(crack_dots, cracks):
            xy, ux, uy = members[m]
            s_ = np.linspace(0.0, 1.0, xy.shape[0])
            dot.set_data([np.interp(frac, s_, xy[:, 0] + scale * ux[:, n])],
                         [np.interp(frac, s_, xy[:, 1] + scale * uy[:, n])])
        phase = "forced" if result.t[n] <= result.t_leave else "free vibration"
        title.set_text(f"{scenario.name}: t = {result.t[n]:.3f} s ({phase}), V = {scenario.speed:g} m/s, "
                       f"deflection × {scale:.3g}")
        return [*lines, wheels, *boxes, *crack_dots, title]

    anim = FuncAnimation(fig, draw, frames=steps.size, blit=False)
    from tqdm import tqdm

    with tqdm(total=steps.size, desc=f"{Path(path).name}", unit="frame", disable=not progress) as bar:
        write_by_name(path, lambda tmp: anim.save(tmp, writer=PillowWriter(fps=fps),
                                                  progress_callback=lambda i, n: bar.update(1)))
    plt.close(fig)
    return path
