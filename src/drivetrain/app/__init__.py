"""The study app: a local web page to move a design's parameters and see its response.

:class:`Study` computes (time response, modes, Bode, metrics) for one design and
manoeuvre at a time; :func:`create_app` serves it as a page with a JSON API
(``drivetrain app``, docs/app.md). Flask and plotly are in the ``app`` extra.
"""

from drivetrain.app.study import Request, Study

__all__ = ["Request", "Study", "create_app"]


def create_app(study, notify=None):
    """The Flask application of a study (:func:`drivetrain.app.page.create_app`)."""
    from drivetrain.app.page import create_app as create

    return create(study, notify)
