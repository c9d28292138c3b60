"""The finite-element model: mesh, beam and cracked elements, sparse K and M, modes, damping, static
response, the deck path and its operator (rows at points, consistent point loads), response points, and
`StructureModel` that builds them once.
"""
