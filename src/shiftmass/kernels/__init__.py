"""Physics kernels: pure numba functions on floats and arrays (SI units, no objects, no I/O)."""
