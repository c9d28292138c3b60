"""Which reduced structure a passage runs on: the method and its size, as a scenario states it (``[reduction]``).

`Reduction` is the user's choice; `fe_frame.reduction.choose.reduce_structure` builds it for a
passage and estimates its error per quantity (`fe_frame.reduction.truncation`). Methods:

* ``"modes"``: normal modes, the first ``n_modes`` or all up to ``cutoff_hz``;
* ``"static-correction"``: those normal modes plus ``n_static`` static residual vectors of the
  train's axle loads (Ritz vectors; they answer quasi-statically, so the time step need not
  resolve them);
* ``"craig-bampton"``: the vertical DOFs of ``boundary_nodes`` evenly spaced deck nodes as the
  boundary, with the fixed-interface modes (the first ``n_modes`` or all up to ``cutoff_hz``);
* ``"cms"``: component-mode synthesis: the frame cut into substructures (one per bay, or at the
  deck positions ``interfaces``), each keeping its fixed-interface modes (the first ``n_modes``
  per substructure, or all up to ``cutoff_hz``), joined on the interface DOFs.

A size not given (or ``"auto"``) is chosen by the automatic rule: start from the band the
passage excites and add modes (vectors, boundary nodes, the cut-off) until every estimated error
is within ``tolerance`` of its quantity's largest peak.

``window = "moving"`` ("cms" on the Exudyn back end) runs the passage in time segments on the bays
the train reaches plus ``lead_bays`` each side, the rest of the viaduct in superelements
(`exudyn_models.moving_window`): a long viaduct at the cost of a short one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from fe_frame.ranges import integer, number

#: The methods a scenario may name (module notes).
METHODS: tuple[str, ...] = ("modes", "static-correction", "craig-bampton", "cms")
#: The word that leaves a size to the automatic rule.
AUTO = "auto"
#: Default tolerance of every estimated error: 0.5 % of the quantity's largest peak over the output points.
DEFAULT_TOLERANCE = 0.005
#: The windows a "cms" reduction may run on (module notes).
WINDOWS: tuple[str, ...] = ("moving",)


def _size(field: str, value: object, kind: str) -> int | float | None:
    if value is None or value == AUTO:
        return None
    if isinstance(value, str):
        raise ValueError(f"{field} must be {kind} or 'auto', got {value!r}")
    return integer(field, value) if kind == "an integer >= 1" else number(field, value, lo=0.0, lo_open=True,
                                                                       unit="Hz")


@dataclass(frozen=True)
class Reduction:
    """The reduced structure a scenario asks for (module notes).

    Parameters
    ----------
    method : {"modes", "static-correction", "craig-bampton", "cms"}
    n_modes : int or "auto", optional
        Normal modes ("modes", "static-correction"), fixed-interface modes ("craig-bampton") or
        fixed-interface modes per substructure ("cms"); excludes ``cutoff_hz``.
    cutoff_hz : float or "auto", optional
        Keep those modes up to this frequency [Hz] instead; excludes ``n_modes``.
    n_static : int or "auto", optional
        Static residual vectors ("static-correction" only).
    boundary_nodes : int or "auto", optional
        Deck nodes of the Craig–Bampton boundary ("craig-bampton" only).
    interfaces : tuple of float, optional
        Deck x [m] where the substructures meet ("cms" only); default: every interior column joint
        (one substructure per bay).
    tolerance : float
        Target of every estimated error, relative to its quantity's largest peak [-], in (0, 1).
    window : {"moving"}, optional
        Run a "cms" model in time segments on a moving window of bays (module notes); None: every bay.
    lead_bays : int, optional
        Bays the moving window keeps beyond those the wheels reach, each side (default 4).
    """

    method: Literal["modes", "static-correction", "craig-bampton", "cms"] = "modes"
    n_modes: int | Literal["auto"] | None = None
    cutoff_hz: float | Literal["auto"] | None = None
    n_static: int | Literal["auto"] | None = None
    boundary_nodes: int | Literal["auto"] | None = None
    interfaces: tuple[float, ...] | None = None
    tolerance: float = DEFAULT_TOLERANCE
    window: Literal["moving"] | None = None
    lead_bays: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise ValueError(f"reduction.method must be one of {', '.join(map(repr, METHODS))}, got {self.method!r}")
        n = _size("reduction.n_modes", self.n_modes, "an integer >= 1")
        f = _size("reduction.cutoff_hz", self.cutoff_hz, "a frequency [Hz] > 0")
        if n is not None and f is not None:
            raise ValueError(f"give reduction.n_modes or reduction.cutoff_hz, not both (got {self.n_modes!r} and "
                             f"{self.cutoff_hz!r})")
        for name, value, method in (("n_static", self.n_static, "static-correction"),
                                    ("boundary_nodes", self.boundary_nodes, "craig-bampton"),
                                    ("interfaces", self.interfaces, "cms")):
            if value is not None and value != AUTO and self.method != method:
                raise ValueError(f"reduction.{name} = {value!r} belongs to method {method!r}, not {self.method!r}")
        ns = _size("reduction.n_static", self.n_static, "an integer >= 1")
        nb = _size("reduction.boundary_nodes", self.boundary_nodes, "an integer >= 1")
        if nb is not None and nb < 2:
            raise ValueError(f"reduction.boundary_nodes must be >= 2 (the deck's ends at least), got {nb}")
        interfaces = None
        if self.interfaces is not None:
            if isinstance(self.interfaces, (str, bytes)) or not hasattr(self.interfaces, "__iter__"):
                raise ValueError(f"reduction.interfaces must be a list of deck x [m], got {self.interfaces!r}")
            interfaces = tuple(number(f"reduction.interfaces[{i}]", x, lo=0.0, lo_open=True, unit="m")
                               for i, x in enumerate(self.interfaces))
            if not interfaces:
                raise ValueError("reduction.interfaces = [] names no interface; leave it out for one substructure "
                                 "per bay")
        if self.window is not None and (not isinstance(self.window, str) or self.window not in WINDOWS):
            raise ValueError(f"reduction.window must be one of {', '.join(map(repr, WINDOWS))}, got {self.window!r}")
        if self.window is not None and self.method != "cms":
            raise ValueError(f"reduction.window = {self.window!r} runs a component-mode model: it needs "
                             f"reduction.method = 'cms', not {self.method!r}")
        if self.lead_bays is not None and self.window is None:
            raise ValueError(f"reduction.lead_bays = {self.lead_bays!r} belongs to a window (reduction.window = "
                             "'moving')")
        lead = None if self.lead_bays is None else integer("reduction.lead_bays", self.lead_bays)
        object.__setattr__(self, "lead_bays", lead)
        tol = number("reduction.tolerance", self.tolerance, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        for name, value in (("n_modes", n), ("cutoff_hz", f), ("n_static", ns), ("boundary_nodes", nb),
                            ("interfaces", interfaces), ("tolerance", tol)):
            object.__setattr__(self, name, value)

    @property
    def automatic(self) -> bool:
        """True when the rule chooses the size (neither ``n_modes`` nor ``cutoff_hz`` given)."""
        return self.n_modes is None and self.cutoff_hz is None

    def describe(self) -> str:
        """The choice in words, e.g. "cms, fixed-interface modes up to 60 Hz per substructure"."""
        size = ("automatic size" if self.automatic else
                f"{self.n_modes} modes" if self.n_modes is not None else f"modes up to {self.cutoff_hz:g} Hz")
        window = "" if self.window is None else f", {self.window} window"
        return f"{self.method}, {size}, tolerance {self.tolerance:.3g}{window}"
