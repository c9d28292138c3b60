"""Validation scripts against published cases (Neves 2012, Yang 1999, Lou 2005, the Table 2.1 frames),
each with a time-step check.
"""
