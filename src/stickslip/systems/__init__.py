"""Mechanical systems built from physics: the 1-DOF pendulum, the lumped chain (its y' = Ay + b
matrices) and the modes of the sectioned continuous string.
"""
