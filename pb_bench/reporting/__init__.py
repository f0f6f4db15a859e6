"""The result files into ``LEADERBOARD.md`` and ``figures/`` (``pb-bench report``).

- :mod:`~pb_bench.reporting.report`: the report, written all or nothing;
- :mod:`~pb_bench.reporting.tables`: the result files (read by :mod:`pb_bench.results`)
  as pandas tables;
- :mod:`~pb_bench.reporting.aggregate` and :mod:`~pb_bench.reporting.stats`: each row
  over its seeds, the bootstrap intervals;
- :mod:`~pb_bench.reporting.claims`: the verdicts on the paper's claims;
- :mod:`~pb_bench.reporting.figures`, :mod:`~pb_bench.reporting.optimal_policy`,
  :mod:`~pb_bench.reporting.animation`: the seaborn figures, the optimum's action maps
  and Ms. Pac-Man's animation.
"""
