"""Figures (matplotlib, functions take an ``ax``) and meshcat scenes. Nothing here computes
what a test would need."""
