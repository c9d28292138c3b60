"""Engineering codes apart from the FE: EN 1990 Annex A2 (acceleration band, comfort), EN 1991-2
(damping, speeds, limits, the settings of the dynamic check) and the HSLM-A trains, as formulas;
the dynamic check that runs the solver is `fe_frame.dynamic_check`.
"""
