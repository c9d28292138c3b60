"""Wheel unloading and loss of contact over speed × rail irregularity (issue 16): `study`."""
