"""The TAM-WG model core: pure numpy, one unit per paper module (docs/model.md maps them)."""

from tamwg_mj.model.agent import Decision, FoodSignal, TamWgAgent
from tamwg_mj.model.params import ModelParams, default_config

__all__ = ["Decision", "FoodSignal", "ModelParams", "TamWgAgent", "default_config"]
