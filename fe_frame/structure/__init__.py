"""Structure descriptions: sections and materials, plane frames, beams, cantilevers, cracks, and the
thesis's structures by name.
"""
