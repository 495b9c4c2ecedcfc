"""aircraftverse: an open re-implementation of the AircraftVerse electric-UAV design system.

Units inside the code are SI (m, kg, s, N, W, A, V, rad) unless a name says otherwise
(``span_mm``); the AircraftVerse file formats (mm, degrees, z-down CAD frame) are converted at
the boundaries. Subpackages, in the order a design flows through them: ``catalog`` (components),
``design`` (grammar, trees, netlists, the generator), ``geometry`` (CAD, mass properties, drag),
``physics`` (the flight-dynamics model and trim sweep), ``pipeline`` (evaluate, build, datasets), then
``learn`` (surrogates, benchmark), ``optimize`` (inverse design), ``viewer`` (the web app) and ``cli``.
"""

__version__ = "0.1.0"

from .errors import AircraftVerseError  # noqa: E402

__all__ = ["AircraftVerseError", "__version__"]
