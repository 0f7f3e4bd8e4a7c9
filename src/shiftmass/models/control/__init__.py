"""Controllers and mass drivers: typed parameter objects that pack themselves for their numba kernels."""
