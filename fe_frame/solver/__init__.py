"""The reference back end: the coupled vehicle–structure equations, Newmark and Wilson-θ, the time
grid, and `run_reference`.
"""
