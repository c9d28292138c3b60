"""Wheel unloading and loss of contact over speed × rail irregularity: `study`."""
