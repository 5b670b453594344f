"""Conventional learners to compare the EN with (tabular Q-learning)."""
