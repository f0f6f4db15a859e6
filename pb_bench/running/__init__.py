"""The leaderboard's cells, run into result files (``pb-bench leaderboard``).

- :mod:`~pb_bench.running.experiments`: the figures' experiment files expanded into cells;
- :mod:`~pb_bench.running.leaderboard`: the runner (resume, reuse, signals, the lock);
- :mod:`~pb_bench.running.cells`: one cell into its result document;
- :mod:`~pb_bench.running.reuse`: cells that are the same run, run once;
- :mod:`~pb_bench.running.executors`: local worker processes or a Dask cluster;
- :mod:`~pb_bench.running.envs` and :mod:`~pb_bench.running.evaluation`: the protocol's
  training and evaluation envs, and the held-out evaluation of any policy;
- :mod:`~pb_bench.running.controllers`, :mod:`~pb_bench.running.demonstrations`,
  :mod:`~pb_bench.running.expected_reward`: the reference controllers, the named
  demonstrations and Figure 5's normalised expected reward.

The result files' format is :mod:`pb_bench.results`'s. Nothing here imports pandas or
:mod:`pb_bench.reporting` (``tests/test_bench_seams.py``).
"""
