"""New matplotlib figures, through pyplot only where pyplot is in use.

Importing pyplot costs a command a few tenths of a second and picks an
interactive backend; a figure that is only saved needs neither.  Where the
caller has imported pyplot (a script that shows figures, a notebook) a figure is
made through it, so that ``plt.show()`` and inline display work as usual.
"""

from __future__ import annotations

import sys

__all__ = ["close_figure", "new_figure"]


def new_figure(**kwargs):
    """A matplotlib Figure (``figsize`` etc. as for ``matplotlib.figure.Figure``)."""
    if "matplotlib.pyplot" in sys.modules:
        return sys.modules["matplotlib.pyplot"].figure(**kwargs)
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def close_figure(fig) -> None:
    """Release a figure: pyplot forgets it if it manages it."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)
