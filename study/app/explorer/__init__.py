"""The design explorer: a local web application over the model (``python -m study explore``).

A shell like the command line: every number it shows comes from :func:`study.model.metrics.evaluate`
and :func:`study.model.records.records` (what ``python -m study evaluate --json`` prints), every figure
from :mod:`study.figures.web`; the callbacks hold no model code of their own.

Framework: Dash (Plotly). Its callbacks are plain Python functions of the page's values, so they
stay one call into the package each; the figures are interactive Plotly charts (zoom, hover, a
crank-angle slider and animation that run in the browser without a round trip); the parallel
coordinates brush natively; the server is a Flask application that binds to 127.0.0.1 and starts
in a thread, so a browser test (and ``--screenshot``) can drive it.

Views
-----
Design view: the 14 parameters as sliders with number fields within the study's bounds, starting at
a named design (or a front row), the planting rate (30..120 plants/min, the crank speed; the plant
spacing kept, as ``python -m study evaluate --rate``) and the plant spacing (150..400 mm, 2 pi
v/omega; the rate kept, the forward speed follows, as ``--spacing``, applied after the rate); each
change is evaluated at once: the metrics and verdicts (the drive's loads and ``accept_drive`` among
them; the hole width and vx at the lowest point, hence their verdicts, at the spacing shown), the
interval of spacings around it over which the design stays accepted and its zero-speed spacing, the
path, the mechanism, the swing, the velocities, the drive torque T_AD + T_BF and the shaking force
over the cycle (the report's ``study.documents.sections.kinetostatics.curves``). Front view: the
global Pareto front of each study as parallel coordinates with brushing, a sortable table of the
brushed designs and "open in design view". Export: a ``--x`` string (with ``--rate`` and
``--spacing``), a TOML entry for ``data/designs.toml``, the path of P as CSV and the workshop sheet
as a zip (``study.documents.sheet.sheet_archive``).

Modules, in the order a request goes through them
--------------------------------------------------
- :mod:`~study.app.explorer.design`: the settings, one design evaluated, typed values, exports;
- :mod:`~study.app.explorer.fronts`: the stored fronts, the subset drawn, brushing, table rows;
- :mod:`~study.app.explorer.panel`: the metrics panel of one record;
- :mod:`~study.app.explorer.layout`: the page (header, design view, front view);
- :mod:`~study.app.explorer.callbacks`: what each change of the page calls;
- :mod:`~study.app.explorer.server`: the application assembled, served on 127.0.0.1;
- :mod:`~study.app.explorer.screenshot`: headless Chromium, the pictures of the manual;
- ``assets/style.css``: the page's style sheet, served by Dash.

Dash and Selenium are imported where they are used, so ``design`` and ``fronts`` import without
the optional dependencies.
"""
