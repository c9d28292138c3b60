"""Braking trains on the thesis's frames: pier sway and column base shear against the vertical-only model: `study`."""
