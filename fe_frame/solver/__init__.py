"""The reference back end: the coupled vehicle–structure equations, Newmark and Wilson-θ, and
`run_reference`; the moving-load fast path (the exact modal recursion of `fe_frame.fem.modal_recursion`).
"""
