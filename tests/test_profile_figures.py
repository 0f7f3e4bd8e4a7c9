"""Figs. 5–6 on both uncertainty profiles at reduced counts: the realistic profile's samples differ from
each other (environment, mass properties, disturbances, sensors) where the paper profile's barely do (only
C_D, which scales disturbance and authority alike), so the spread of the max travel is ≥ 10× larger and the
95 % intervals of the 3σ value are wider; the profile reaches the data, the caption and the command line."""

from __future__ import annotations

import numpy as np
import pytest

from shiftmass.analyses.pid_study import sweep
from shiftmass.analyses.registry import run_figure

POINTS = {"fig5": ("mass_fraction", (0.03,), {"d_p_over_radius": 0.03}),
          "fig6": ("d_p_over_radius", (-0.03,), {"mass_fraction": 0.03})}


@pytest.mark.parametrize("figure", sorted(POINTS))
def test_realistic_spread_is_at_least_ten_times_the_paper_spread(figure):
    parameter, values, fixed = POINTS[figure]
    runs = {profile: sweep(parameter, values, fixed, True, altitudes=(300.0,), samples=6, profile=profile)
            for profile in ("paper", "realistic")}
    spread, width = {}, {}
    for profile, data in runs.items():
        assert data.attrs["profile"] == profile and int(data.failed.sum()) == 0
        travel = data.shifting_range.values.ravel()
        spread[profile] = np.std(travel, ddof=1)
        low, high = data.shifting_range_3sigma_ci.values.reshape(2)
        width[profile] = high - low
    assert spread["realistic"] >= 10.0 * spread["paper"], spread
    assert width["realistic"] > width["paper"], width
    # the paper profile is the study as it was: the same C_D draws, so the same samples as before the release
    assert spread["paper"] > 0.0


def test_profile_reaches_only_the_figures_that_take_one(tmp_path):
    with pytest.raises(ValueError, match="no uncertainty profile"):
        run_figure("fig4", tmp_path, quick=True, profile="paper")
