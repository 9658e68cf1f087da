"""Gait: the velocity command filter, the swing profile, the scheduler and its schedule,
the capture-point trigger of recovery steps."""

from nao_locomotion.gait.capture_step import BalanceObservation, CaptureAssessment
from nao_locomotion.gait.command_filter import (
    CommandFilterParams,
    FilteredCommand,
    RequestVerdict,
    VelocityCommand,
    VelocityCommandFilter,
)
from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.gait.gait_scheduler import (
    LEFT,
    RIGHT,
    GaitObservation,
    GaitParams,
    GaitScheduler,
    Phase,
)
from nao_locomotion.gait.swing_profile import SwingProfile

__all__ = [
    "LEFT",
    "RIGHT",
    "BalanceObservation",
    "CaptureAssessment",
    "CommandFilterParams",
    "ContactSchedule",
    "FilteredCommand",
    "GaitObservation",
    "GaitParams",
    "GaitScheduler",
    "Phase",
    "RequestVerdict",
    "SwingProfile",
    "VelocityCommand",
    "VelocityCommandFilter",
]
