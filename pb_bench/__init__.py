"""The ``pb-bench`` command: run, evaluate and compare learners on the paper's domains.

By stage:

- :mod:`pb_bench.running`: the leaderboard's cells, from the experiment files (data,
  ``pb_bench/experiments/*.toml``) to their results: the protocol's envs and held-out
  evaluation, the reference controllers, the executors and the runner;
- :mod:`pb_bench.results`: the result files' format, its one owner: the hash, the
  version, the ``<figure>/<hash>.json`` layout, writing, reading and checking;
- :mod:`pb_bench.reporting`: the result files into ``LEADERBOARD.md`` and the figures
  (the pandas tables, the statistics, the claims, seaborn);
- :mod:`pb_bench.commands`: the command line, ``pb-bench`` (:mod:`pb_bench.commands.cli`)
  and the commands of one learner or controller (train, evaluate, rollout).

Layering: the commands import both stages; reporting reads what running wrote, through
:mod:`pb_bench.results`, and takes from running only what a report must agree with (a
profile's cells, the evaluation's tie generator); running imports no reporting, so no
code of the runner needs pandas or matplotlib (its processes still load pandas through
LightGBM, which imports it when it is installed). ``pb_bench`` composes ``pb_envs``,
``agents`` and ``demos``; none of them imports it.
"""
