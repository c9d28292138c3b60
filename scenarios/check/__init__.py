"""The EN 1991-2 dynamic check of one bridge from a scenario, and its one-page report (``vsi check``).
"""
