"""captive: towing-tank captive model tests (OTT, RAT) to hydrodynamic manoeuvring derivatives.

>>> import captive
>>> campaign = captive.load_campaign("sample_runs/H-full")      # doctest: +SKIP
>>> result = captive.fit(campaign, model="inoue1981")            # doctest: +SKIP
>>> result.coefficients                                          # doctest: +SKIP
"""

from .campaign import Campaign, LoadCondition, Ship, load_campaign
from .conventions import Conventions
from .errors import (
    CampaignError,
    CampaignWarning,
    CaptiveError,
    FitError,
    IdentifiabilityError,
    RecordError,
)
from .fit import FitResult, check_identifiability, fit
from .models import MODELS, ModelForm, Term, get_model

__version__ = "0.1.0"

__all__ = [
    "MODELS",
    "Campaign",
    "CampaignError",
    "CampaignWarning",
    "CaptiveError",
    "Conventions",
    "FitError",
    "FitResult",
    "IdentifiabilityError",
    "LoadCondition",
    "ModelForm",
    "RecordError",
    "Ship",
    "Term",
    "check_identifiability",
    "fit",
    "get_model",
    "load_campaign",
]
