"""Gait: the velocity command filter, the swing profile, the scheduler and its schedule."""

from nao_locomotion.gait.command_filter import (
    COMMAND_FILTER_SCHEMA,
    FilteredCommand,
    RequestVerdict,
    VelocityCommand,
    VelocityCommandFilter,
)
from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.gait.gait_scheduler import (
    GAIT_SCHEMA,
    LEFT,
    RIGHT,
    GaitObservation,
    GaitScheduler,
    Phase,
)
from nao_locomotion.gait.swing_profile import SwingProfile

__all__ = [
    "COMMAND_FILTER_SCHEMA",
    "GAIT_SCHEMA",
    "LEFT",
    "RIGHT",
    "ContactSchedule",
    "FilteredCommand",
    "GaitObservation",
    "GaitScheduler",
    "Phase",
    "RequestVerdict",
    "SwingProfile",
    "VelocityCommand",
    "VelocityCommandFilter",
]
