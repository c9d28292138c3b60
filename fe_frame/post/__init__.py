"""Post-processing that never knows which back end ran: DMF, impact factor, static reference, spectra,
critical and cancellation speeds, and the EN low-pass filter.
"""
