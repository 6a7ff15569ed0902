"""Outcomes of runs: the model-independent summary (regime, cycle, severity), the exact pendulum's
analysis (eqs. 10-14) and the vectorised closed form used by maps.
"""
