"""Rail irregularity profiles r(x): sinusoids, sampled and random profiles from track spectra, steps,
ramps and dipped joints.
"""
