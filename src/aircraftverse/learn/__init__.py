"""Learning from designs: the AircraftVerse 749-dim token encoding, tabular features, surrogate models.

The names below load their submodule on first use (PEP 562), so that importing a submodule such as
``aircraftverse.learn.tasks`` (the CLI does, to build its parser) does not pull in the features'
compiled kernels. The per-design feature function is ``aircraftverse.learn.features.features``
(``aircraftverse.learn.features`` is its module).
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "features": ("FEATURE_NAMES", "FEATURE_UNITS", "DesignFeatures", "design_features", "feature_matrix",
                 "read_features"),
    "tokenizer": ("ATTRIBUTE_KEYS", "ENCODING_FILE", "FLOAT_MARKER", "KEY_ALIASES", "NormStats", "Tokenizer",
                  "Vocabulary", "normalize"),
}
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
