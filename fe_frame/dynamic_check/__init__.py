"""The EN 1991-2 dynamic check of a bridge: the rules of `fe_frame.codes` applied to moving-load runs
of the solver over the HSLM-A trains and the speeds up to 1.2 times the line speed.
"""
