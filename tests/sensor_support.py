"""A probe controller for the sensor tests: logs what the controller is handed (the measured state and the
navigation channels) at every update and commands a slow travel sweep of the first mass."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit


@njit(cache=True)
def probe(t, y, nav, p, state, command):
    log = p[0]
    k = int(state[0])
    state[0] += 1.0
    n = y.shape[0]
    for i in range(n):
        log[k, i] = y[i]
    for i in range(nav.shape[0]):
        log[k, n + i] = nav[i]
    for i in range(command.shape[0]):
        command[i] = 0.0
    command[0] = 0.004 * math.sin(t / 40.0)


@dataclass
class Probe:
    updates: int
    state_size: int
    nav_size: int = 9

    def __post_init__(self):
        self.log = np.full((self.updates, self.state_size + self.nav_size), np.nan)

    kernel = staticmethod(probe)

    def parameters(self):
        return (self.log,)

    def state(self):
        return np.zeros(1)
