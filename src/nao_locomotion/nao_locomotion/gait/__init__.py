"""Gait: the contact schedule and the scheduler that produces it."""

from nao_locomotion.gait.contact_schedule import ContactSchedule

__all__ = ["ContactSchedule"]
