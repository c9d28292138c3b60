"""Reduced structures: truncated normal modes, static correction and Craig–Bampton (`ReducedModel`),
the automatic mode selection, and the passage metrics a reduction is judged on.
"""
