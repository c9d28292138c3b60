"""Structure descriptions: sections and materials, plane frames, beams, cantilevers and cracks (the
thesis's structures by name, whose cracks sit at mesh points, are `fe_frame.fem.structure_library`).
"""
