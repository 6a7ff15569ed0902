"""Solvers of the systems: the closed-form pendulum, exact affine flows and event location, the
event-driven chain solver, the method of characteristics for the distributed string. Every
solution samples the same series (:data:`stickslip.solvers.phases.SAMPLE_UNITS`).
"""
