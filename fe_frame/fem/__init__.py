"""The finite-element model: mesh, beam and cracked elements, sparse K and M, modes, damping, static
response, the deck path and its operator (rows at points, consistent point loads), response points,
reduced bases on them (normal modes, Craig–Bampton: `ReducedModel`), the exact recursion of uncoupled modal
oscillators, `StructureModel` that builds them once,
and the thesis's structures by name (their cracks sit at thesis points, the centres of mesh elements).
"""
