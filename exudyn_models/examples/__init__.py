"""Vehicles users bring, as examples: Exudyn plug-ins a scenario names by their builder.

`exudyn_models.examples.bump_stop_coach` — a 10-DOF coach whose secondary suspension has bump
stops with a clearance (a nonlinear force with an analytic Jacobian); `exudyn_models.examples.jacobs_pair`
— two car bodies articulated on a shared (Jacobs) bogie. Each comes with a scenario file in
`scenarios/data/examples/` (``bump_stop_coach.toml``, ``jacobs_pair.toml``); the plug-in rules are
`exudyn_models.vehicle_plugin`'s, the building blocks `exudyn_models.vehicle_items`'.
"""
