"""The swings a contact schedule holds: lift-off node and touchdown node per sole."""

import numpy as np

from nao_locomotion.gait.contact_schedule import LEFT, RIGHT, ContactSchedule


def test_swings_in_progress_inside_and_past_the_horizon():
    contact = np.ones((10, 2))
    contact[:3, LEFT] = 0.0    # swinging at node 0, lands at node 3
    contact[7:, LEFT] = 0.0    # lifts off at node 7, lands past the horizon
    contact[4:6, RIGHT] = 0.0  # a whole swing inside the horizon
    zeros = np.zeros((10, 2))
    schedule = ContactSchedule(0.0, 0.02, contact, zeros, zeros)
    assert schedule.swings(LEFT) == [(0, 3), (7, None)]
    assert schedule.swings(RIGHT) == [(4, 6)]
    assert ContactSchedule.standing(0.0, 0.02, 9).swings(LEFT) == []
