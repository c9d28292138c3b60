"""Reducing a structure for a passage: static correction, component-mode synthesis, the automatic mode
selection, and the passage metrics a reduction is judged on (the reduced model itself,
`ReducedModel`, is part of the FE model: `fe_frame.fem.reduced_model`).
"""
