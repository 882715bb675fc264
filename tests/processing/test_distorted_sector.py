"""The distorted sector drawn on the stall and profile figures (Figs. 4.1, 4.10, 4.13) comes from the run's screen
(issue 12: no hard-coded 120-240 deg): the thesis rig's screen at angle 0 blocks 120 deg < theta < 240 deg (Ch. 2,
centre 180 deg); turning it by s moves the sector by s."""

import numpy as np
import pytest

from analysis.processing import figures as F
from analysis.processing.steps import _distorted_sector

ROW = {"distortion_magnitude": 1.9, "distortion_extent_deg": 120.0, "screen_angle_deg": 0.0}


@pytest.mark.parametrize(
    "screen, expected", [(0.0, (120.0, 120.0)), (30.0, (150.0, 120.0)), (200.0, (320.0, 120.0)), (-90.0, (30.0, 120.0))]
)
def test_the_sector_follows_the_screen(screen, expected):
    assert _distorted_sector({**ROW, "screen_angle_deg": screen}) == pytest.approx(expected)


def test_screen_frame_and_uniform_flow():
    assert _distorted_sector({**ROW, "screen_angle_deg": 75.0}, screen_angle_deg=0.0) == pytest.approx((120.0, 120.0))
    assert _distorted_sector({**ROW, "distortion_magnitude": 0.0, "distortion_extent_deg": 0.0}) is None


def test_a_sector_past_360_is_shaded_as_two_spans():
    theta = np.arange(16) * 22.5
    fig = F.fig_std_by_sign(theta, np.ones(16), np.ones(16), sector=_distorted_sector({**ROW, "screen_angle_deg": 200}))
    spans = [p.get_x() for p in fig.axes[0].patches]  # axvspan rectangles: (x0, width)
    widths = sorted(round(p.get_width(), 6) for p in fig.axes[0].patches)
    assert sorted(round(x, 6) for x in spans) == [0.0, 320.0] and widths == [40.0, 80.0]
    assert not F.fig_std_by_sign(theta, np.ones(16), np.ones(16)).axes[0].patches  # uniform flow: nothing shaded
