"""captive: towing-tank captive model tests (OTT, RAT) to hydrodynamic manoeuvring derivatives.

>>> import captive
>>> campaign = captive.load_campaign("sample_runs/H-full")      # doctest: +SKIP
>>> result = captive.fit(campaign, model="inoue1981")            # doctest: +SKIP
>>> result.coefficients                                          # doctest: +SKIP

``import captive`` loads only the typed errors: every other name below is imported from its
module on first use (PEP 562), so that a script or the command line starts without paying for
pandas, scipy, statsmodels or matplotlib before it needs them.
"""

__version__ = "0.1.0"          # before the imports: submodules read it

import sys as _sys
import types as _types
from importlib import import_module as _import_module
from typing import TYPE_CHECKING, Any

from .errors import (
    BatchError,
    CampaignError,
    CampaignWarning,
    CaptiveError,
    ConditionsError,
    ConditionsWarning,
    ConventionError,
    FitError,
    FormulaError,
    GeometryError,
    IdentifiabilityError,
    InertiaWarning,
    ManoeuvreError,
    ManoeuvreWarning,
    MismatchError,
    OutputLockedError,
    PlotError,
    PMMWarning,
    ReaderCrashError,
    ReadLimitError,
    RecordError,
    RecordWarning,
    RegressionWarning,
    ShipModelError,
    UncertaintyError,
)

if TYPE_CHECKING:                       # what the lazy names are, for type checkers and IDEs
    from .analysis import CampaignAnalysis, analyse
    from .bootstrap import bootstrap
    from .campaign import Campaign, LoadCondition, Ship, load_campaign
    from .conventions import Conventions
    from .fit import FitResult, check_identifiability, fit
    from .io import read_record
    from .io.profile import load_profile
    from .models import MODELS, ModelForm, Term, get_model
    from .reduce import reduce_directory, reduce_record
    from .selection import compare_models

# name -> the module that defines it, imported on first access
_LAZY = {
    "CampaignAnalysis": "analysis", "analyse": "analysis",
    "bootstrap": "bootstrap",
    "Campaign": "campaign", "LoadCondition": "campaign", "Ship": "campaign",
    "load_campaign": "campaign",
    "Conventions": "conventions",
    "FitResult": "fit", "check_identifiability": "fit", "fit": "fit",
    "read_record": "io",
    "load_profile": "io.profile",
    "MODELS": "models", "ModelForm": "models", "Term": "models", "get_model": "models",
    "reduce_directory": "reduce", "reduce_record": "reduce",
    "compare_models": "selection",
}
# functions named like the module that defines them: the function is ``captive.<name>``
_SHADOWING = frozenset(n for n, m in _LAZY.items() if n == m)

__all__ = [
    "MODELS",
    "BatchError",
    "Campaign",
    "CampaignAnalysis",
    "CampaignError",
    "CampaignWarning",
    "CaptiveError",
    "ConventionError",
    "ConditionsError",
    "ConditionsWarning",
    "Conventions",
    "FitError",
    "FitResult",
    "FormulaError",
    "GeometryError",
    "IdentifiabilityError",
    "InertiaWarning",
    "LoadCondition",
    "ManoeuvreError",
    "ManoeuvreWarning",
    "MismatchError",
    "ModelForm",
    "PlotError",
    "PMMWarning",
    "OutputLockedError",
    "ReadLimitError",
    "ReaderCrashError",
    "RecordError",
    "RecordWarning",
    "RegressionWarning",
    "Ship",
    "ShipModelError",
    "Term",
    "UncertaintyError",
    "analyse",
    "bootstrap",
    "check_identifiability",
    "compare_models",
    "fit",
    "get_model",
    "load_campaign",
    "load_profile",
    "read_record",
    "reduce_directory",
    "reduce_record",
]


def __getattr__(name: str) -> Any:
    """The public names, each imported from its module when first asked for."""
    module = _LAZY.get(name)
    if module is None:
        try:                                   # a submodule: captive.plot, captive.compare...
            return _import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(_import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


class _Package(_types.ModuleType):
    """The package module: importing the submodules ``captive.fit`` and ``captive.bootstrap``
    must not replace the functions of those names (the import system sets a loaded submodule
    as an attribute of its package)."""

    def __setattr__(self, name: str, value: object) -> None:
        if name in _SHADOWING and isinstance(value, _types.ModuleType):
            return
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package
