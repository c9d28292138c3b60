"""The reduction study's component-mode strategy: one Craig–Bampton substructure per bay.

`cms_variants` gives the study (`scenarios.reduction_study.study`) the component-mode models of a
case beside its global-mode ones: the frame split at its interior column joints
(`fe_frame.reduction.component_modes`), every substructure keeping its fixed-interface modes
up to f_EN = max(30 Hz, 1.5·f₁, f₃) and up to the selection rule's cut-off f_cut
(`fe_frame.reduction.mode_selection.Band`), plus the interface DOFs. Mode selection is per
substructure: each keeps the modes of its own fixed-interface problem below the cut-off.

A model is left out, with the reason in the returned notes, where CMS does not apply:
modal damping (no substructure split of a global low-rank term), a crack on an interface,
or a highest Ritz frequency (the interface constraint modes) above what the case's time
step resolves.
"""

from __future__ import annotations

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.mode_selection import Band

#: The study's family name of these models.
FAMILY = "component-modes"


def cms_variants(model: StructureModel, band: Band, f_dt: float) -> tuple[list[tuple[str, str, ReducedModel]],
                                                                          list[str]]:
    """Component-mode models of ``model`` for the study, and notes on those left out.

    Parameters
    ----------
    model : StructureModel
    band : Band
        The selection rule's band of the case (f_EN as ``filter_hz``, f_cut as ``cutoff_hz``).
    f_dt : float
        Highest frequency the case's time step resolves, 1/(10·dt) [Hz].

    Returns
    -------
    variants : list of (family, label, ReducedModel)
    notes : list of str
    """
    out, notes = [], []
    for name, f in (("f_EN", band.filter_hz), ("f_cut", band.cutoff_hz)):
        label = f"CMS per bay, fixed-interface ≤ {name} = {f:.3g} Hz"
        try:
            cms = component_modes(model, max_frequency_hz=f)
        except ValueError as exc:
            notes.append(f"{label}: not built ({exc})")
            continue
        f_max = float(cms.reduced.omega.max()) / (2 * np.pi)
        if f_max > f_dt:
            notes.append(f"{label}: its highest Ritz frequency {f_max:.4g} Hz is above the {f_dt:.4g} Hz the "
                         "case's time step resolves")
            continue
        modes = "+".join(str(c.n_modes) for c in cms.components)
        out.append((FAMILY, f"{label} ({len(cms.components)} bays, modes {modes}, "
                    f"{cms.interface_nodes.size} interfaces)", cms.reduced))
    return out, notes
