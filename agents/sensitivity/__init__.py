"""The sensitivity study of the stated (unsourced) parameters (``scoop-gym validate --what sensitivity``).

- :mod:`.parameters`: the stated values of docs/modelling.md, their plausible ranges and how a setting changes
  the hands and the scene.
- :mod:`.measure`: the headline conclusions, each with its interval, for one setting; the objective's flat
  directions around the GA's optima.
- :mod:`.study`: every setting, resumably, and the labels (robust, depends on, inconclusive).
- :mod:`.report`: the tornado plots and the page (docs/sensitivity.md), from the results file.
"""

from .parameters import PARAMETERS, StatedParameter, parameter
from .study import CONCLUSIONS, run_study

__all__ = ["CONCLUSIONS", "PARAMETERS", "StatedParameter", "parameter", "run_study"]
