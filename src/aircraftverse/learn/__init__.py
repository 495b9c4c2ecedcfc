"""Learning from designs: the AircraftVerse 749-dim token encoding and tabular features for surrogates."""

from .features import (
    FEATURE_NAMES,
    FEATURE_UNITS,
    DesignFeatures,
    design_features,
    feature_matrix,
    features,
    read_features,
)
from .tokenizer import (
    ATTRIBUTE_KEYS,
    ENCODING_FILE,
    FLOAT_MARKER,
    KEY_ALIASES,
    NormStats,
    Tokenizer,
    Vocabulary,
    normalize,
)

__all__ = [
    "ATTRIBUTE_KEYS",
    "ENCODING_FILE",
    "FEATURE_NAMES",
    "FEATURE_UNITS",
    "FLOAT_MARKER",
    "KEY_ALIASES",
    "DesignFeatures",
    "NormStats",
    "Tokenizer",
    "Vocabulary",
    "design_features",
    "feature_matrix",
    "features",
    "normalize",
    "read_features",
]
