"""What the Barrett hand can reach: a necessary test for grasp contacts.

The apertures come from the CGA kinematics over a grid of configurations, so they follow
``BarrettParams``. The exact test (the finger angles and hand pose that put the
fingertips on the contacts) is the target solver of the next section.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..hand import BarrettKinematics, BarrettParams

#: Slack (m) kept from the extreme apertures.
MARGIN = 0.005


@dataclass(frozen=True)
class HandReach:
    """Apertures of the hand (m).

    Attributes
    ----------
    max_aperture : float
        The largest distance from F3's fingertip to the midpoint of the F1 and F2
        fingertips (the open hand).
    max_pair : float
        The largest distance between the F1 and F2 fingertips.

    The hand closes fully (both smallest distances are about 0), so there is no lower
    bound to test.
    """

    max_aperture: float
    max_pair: float

    def problems(self, contacts: np.ndarray) -> str:
        """Why the hand cannot take contacts (3, 3) (F1, F2, F3), or "" if it may."""
        p1, p2, p3 = contacts
        width = np.linalg.norm(p3 - 0.5 * (p1 + p2))
        pair = np.linalg.norm(p1 - p2)
        if width > self.max_aperture - MARGIN:
            return (f"F3 to F1/F2 width {1000 * width:.0f} mm exceeds the hand's opening "
                    f"{1000 * (self.max_aperture - MARGIN):.0f} mm")
        if pair > self.max_pair - MARGIN:
            return (f"F1-F2 distance {1000 * pair:.0f} mm exceeds the hand's "
                    f"{1000 * (self.max_pair - MARGIN):.0f} mm")
        return ""


@lru_cache(maxsize=8)
def hand_reach(params: BarrettParams = BarrettParams()) -> HandReach:
    """The :class:`HandReach` of a hand (cached per parameter set): the extremes over a
    grid of spread and inner angles, F3 and F1/F2 closing independently."""
    kinematics = BarrettKinematics(params)
    spread = np.linspace(params.spread_range[0], params.spread_range[1], 13)
    inner = np.linspace(params.inner_range[0], params.inner_range[1], 15)
    grid = np.array([[s, a, a, b] for s in spread for a in inner for b in inner])
    tips = kinematics.fingertip_positions(grid)
    width = np.linalg.norm(tips[:, 2] - 0.5 * (tips[:, 0] + tips[:, 1]), axis=-1)
    pair = np.linalg.norm(tips[:, 0] - tips[:, 1], axis=-1)
    return HandReach(float(width.max()), float(pair.max()))
