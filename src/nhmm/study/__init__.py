"""Studies: sweeps and Monte Carlo over scenarios, plant mismatch and noise.

:mod:`.spec` (the study file and its runs), :mod:`.execute` (local pool or Dask,
Parquet results, resume), :mod:`.report` (figures, Markdown), :mod:`.cli`
(``nhmm study``).
"""
