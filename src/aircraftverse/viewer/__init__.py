"""The dataset viewer: a FastAPI app over a dataset folder — designs list, design pages, dataset plots, JSON API.

Read in this order: ``columns`` (the list's columns and row record), ``table`` (the index read once),
``query`` (URL parameters → filters, sort, page), ``files`` (paths confined to the dataset folder, file
checks), ``detail`` (a design page's data), ``parts``, ``thumbs``, ``summary``, ``predictions`` (optional
surrogates), ``app`` (routes), ``server`` (binding and running). The pages are the static files in
``static/`` (plain HTML + JavaScript, plotly.js from the installed plotly package; nothing from a CDN).
"""

from __future__ import annotations

__all__ = ["create_app"]


def __getattr__(name: str):
    if name == "create_app":
        from .app import create_app

        return create_app
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
