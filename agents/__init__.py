"""Learners and reference policies for the paper's domains.

``agents`` depends on Gymnasium spaces, numpy and LightGBM only, never on the bench.
"""
