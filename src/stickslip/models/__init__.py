"""String models behind one protocol (:class:`~stickslip.models.base.Model`) and a registry.

``build_model(case)`` returns the model the case names; :func:`register_model` adds one.
"""

from .base import BaseModel, Model, bisect_critical_wob, bit_friction, build_model, model_names, register_model
from .distributed import DistributedModel
from .lumped import LumpedModel
from .pendulum import PendulumModel

__all__ = [
    "BaseModel",
    "DistributedModel",
    "LumpedModel",
    "Model",
    "PendulumModel",
    "bisect_critical_wob",
    "bit_friction",
    "build_model",
    "model_names",
    "register_model",
]
