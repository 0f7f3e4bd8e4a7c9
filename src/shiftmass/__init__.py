"""shiftmass: attitude control with internal shifting masses in very low Earth orbit.

Layers (imports point one way only): ``kernels`` (numba physics) -> ``models`` (typed objects)
-> ``simulation`` -> ``analyses`` -> ``cli``. See docs/architecture.md.
"""

__version__ = "0.1.0"
