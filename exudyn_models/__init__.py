"""exudyn_models: the Exudyn back end — the frame as a reduced (modal / CMS) body, the train as Exudyn
bodies and spring-dampers, the wheels held on the rail by time-varying constraints.

`run_exudyn(scenario)` runs one passage and returns the same `fe_frame.results.Result` as the
reference back end (`fe_frame.run_reference`); `ExudynSystem` assembles one system and re-runs
it at other speeds. Vehicles users bring are Exudyn plug-ins (`exudyn_models.vehicle_plugin`,
examples in `exudyn_models.examples`).
"""

from exudyn_models.backend import ExudynSystem, run_exudyn

__all__ = ["ExudynSystem", "run_exudyn"]
