"""The seed paper reproduced: every figure and table, the claims judged, errata and validation.

:func:`build_paper` is what ``geardyn paper`` calls. The report is built from *parts*
(:data:`~geardyn.report.paper.registry.PARTS`), each a function computing its data from the
library and returning figures, tables and claims with computed verdicts
(:mod:`geardyn.report.paper.core`); :mod:`geardyn.report.paper.html` renders them with the
jinja2 templates in ``geardyn/report/templates``.
"""

from geardyn.report.paper.build import PaperResult, build_paper, check_output_dir

__all__ = ["PaperResult", "build_paper", "check_output_dir"]
