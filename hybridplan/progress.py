"""Progress bars (tqdm) for long runs: a widget in Jupyter where ipywidgets is installed, text otherwise."""

from __future__ import annotations

__all__ = ["progress_bar"]


def progress_bar(*, disable=False, **kw):
    """A tqdm bar: a widget in Jupyter when ipywidgets is there, text otherwise, without warnings."""
    import warnings

    if disable:
        from tqdm import tqdm
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tqdm.auto warns when ipywidgets is missing, then falls back
            from tqdm.auto import tqdm
    return tqdm(disable=disable, **kw)
