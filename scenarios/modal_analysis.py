"""Modal analysis of one structure as a study: modes, participation, a table and a JSON record."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from typing import Literal

from fe_frame.fem.assembly import Assembled, assemble
from fe_frame.fem.mesh import Mesh, mesh_structure
from fe_frame.fem.modal import KIND_RULE, Modes, Participation, participation, solve_modes
from fe_frame.structure.frames import Structure


@dataclass(frozen=True)
class ModalAnalysis:
    """Everything a modal study of ``structure`` produced.

    Attributes
    ----------
    label : str
        Name of the structure (a library name or a file stem).
    structure : Structure
    mesh : Mesh
    system : Assembled
        K, M on the free DOFs.
    modes : Modes
        The lowest ``modes.n_modes`` modes, ascending.
    participation : Participation
        Per-mode energy shares (deck vertical, horizontal, vertical).
    """

    label: str
    structure: Structure
    mesh: Mesh
    system: Assembled
    modes: Modes
    participation: Participation

    def table(self) -> str:
        """A fixed-width text table: mode, f [Hz], ω [rad/s], the three shares and the dominant kind, with the
        kind's rule below it (`fe_frame.fem.modal.KIND_RULE`)."""
        p = self.participation
        head = f"{'mode':>4}  {'f [Hz]':>11}  {'omega [rad/s]':>13}  {'deck-vert':>9}  {'horiz':>6}  {'vert':>6}"
        lines = [head + "  dominant"]
        for k, kind in enumerate(p.kind_labels()):
            lines.append(
                f"{k + 1:>4}  {self.modes.frequencies_hz[k]:>11.5f}  {self.modes.omega[k]:>13.5f}  "
                f"{p.deck_vertical[k]:>9.3f}  {p.horizontal[k]:>6.3f}  {p.vertical[k]:>6.3f}  {kind}"
            )
        return "\n".join(lines + ["", textwrap.fill(KIND_RULE, 100)])

    def record(self) -> dict:
        """A JSON-ready summary: sizes and, per mode, frequency, shares and dominant kind."""
        p = self.participation
        return {
            "structure": self.label,
            "n_elements": self.mesh.n_elements,
            "n_free_dofs": self.system.dofs.n_free,
            "total_mass_kg": self.mesh.total_mass(),
            "modes": [
                {
                    "mode": k + 1,
                    "frequency_hz": float(self.modes.frequencies_hz[k]),
                    "omega_rad_s": float(self.modes.omega[k]),
                    "deck_vertical": float(p.deck_vertical[k]),
                    "horizontal": float(p.horizontal[k]),
                    "vertical": float(p.vertical[k]),
                    "dominant": kind,
                }
                for k, kind in enumerate(p.kind_labels())
            ],
            "dominant_rule": KIND_RULE,
        }


def analyse(
    structure: Structure,
    n_modes: int,
    *,
    label: str = "structure",
    mass: Literal["consistent", "lumped"] = "consistent",
    method: Literal["auto", "dense", "sparse"] = "auto",
) -> ModalAnalysis:
    """Mesh, assemble and solve ``structure`` for its lowest ``n_modes`` modes.

    ``n_modes`` larger than the free DOFs is an error (raised by `fe_frame.fem.modal.solve_modes`).
    """
    mesh = mesh_structure(structure)
    system = assemble(mesh, mass=mass)
    modes = solve_modes(system, n_modes, method=method)
    return ModalAnalysis(label, structure, mesh, system, modes, participation(mesh, system, modes))
