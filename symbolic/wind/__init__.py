"""Wind models, chosen by name from one registry (the ``model:`` key of a wind file).

To add a model: a module beside ``chinese_hat`` with a frozen dataclass that
implements ``base.WindModel`` (its fields are the wind file's constants),
and one line in ``WIND_MODELS``.
"""

from __future__ import annotations

from .base import SampledHistory, WindHistory, WindModel, evaluation_offsets_m
from .chinese_hat import ChineseHatGust
from .turbulent import RealisationKey, TurbulentHistory, TurbulentWind

WIND_MODELS: dict[str, type[WindModel]] = {ChineseHatGust.key: ChineseHatGust, TurbulentWind.key: TurbulentWind}
#: the model a wind file without a ``model:`` key means, and the one used when none is given
DEFAULT_MODEL = ChineseHatGust.key


def default_wind_model() -> WindModel:
    return WIND_MODELS[DEFAULT_MODEL]()


__all__ = ["WIND_MODELS", "DEFAULT_MODEL", "WindModel", "WindHistory", "SampledHistory", "default_wind_model",
           "evaluation_offsets_m", "TurbulentWind", "TurbulentHistory", "RealisationKey"]
