"""Command-line interface (``shiftmass``)."""
