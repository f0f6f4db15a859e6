"""The trees of PolicyBoost and NPPG: LightGBM regression trees, read, summed and pruned.

- :mod:`agents.trees.model_text`: the parser of LightGBM's model text (the format and
  LightGBM's node decision);
- :mod:`agents.trees.forest`: a growing sum of trees, evaluated by compiled code,
  bit-identical to LightGBM's ``predict``;
- :mod:`agents.trees.pruning`: reduced-error pruning and backfitting of one tree, as
  WEKA's REPTree (the authors' trees);
- :mod:`agents.trees.potential`: the potential Ψ, an additive model of those trees over
  discrete actions (:class:`~agents.trees.potential.TreePotential`) or one per action
  dimension (:class:`~agents.trees.potential.VectorTreePotential`).
"""
