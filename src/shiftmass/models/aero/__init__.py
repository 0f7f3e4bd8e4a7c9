"""Aerodynamics: Sentman gas-surface interaction, sphere and panel bodies, truth and on-board estimate models."""
