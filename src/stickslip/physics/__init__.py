"""Physics at the bottom: section geometry, damping variants, bit friction laws, top drives, the free
oscillator and the exact stick-slip onset (critical WOB). Pure functions and frozen components in SI;
no solver, file or CLI imports.
"""
