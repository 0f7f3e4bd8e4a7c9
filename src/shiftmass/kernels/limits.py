"""Sizes fixed by the compiled kernels, importable without numba (the scenario checks read them)."""

MAX_MASSES = 6
"""Largest number of masses the exact face enumeration (3^N faces) of ``steering`` is used for."""
