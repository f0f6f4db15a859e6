"""The command line: ``pb-bench`` (:mod:`~pb_bench.commands.cli`) and its commands.

The leaderboard's and the report's commands are their stages' (:mod:`pb_bench.running`,
:mod:`pb_bench.reporting`); here are the commands of one learner or controller,
:mod:`~pb_bench.commands.train`, :mod:`~pb_bench.commands.evaluate` and
:mod:`~pb_bench.commands.rollout`, with what they share: :mod:`~pb_bench.commands.memory`
(whether the episodes asked for fit in memory) and :mod:`~pb_bench.commands.help_text`
(the docstrings shown by ``--help``).
"""
