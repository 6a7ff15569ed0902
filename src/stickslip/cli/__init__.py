"""The ``stickslip`` command line (one module per command group; :func:`main` is the entry point)."""

from .app import app, main

__all__ = ["app", "main"]
