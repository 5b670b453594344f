"""Figures like the paper's (matplotlib) and the markdown report beside its numbers."""
