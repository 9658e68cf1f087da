"""``/state_estimate/contacts``: the estimator's sole contacts as a sensor_msgs/JointState.

The one encoding on the wire (the state estimator encodes, the gait scheduler decodes;
recorded bags use it): ``header.stamp`` = the sensor sample's time; ``name`` =
``["l_sole", "r_sole"]`` (a decoder maps by name); ``position`` = contact flag the
estimator used (1.0 stance, 0.0 swing); ``effort`` = measured normal force (N);
``velocity`` empty.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass

from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState

from nao_locomotion.model import SOLE_FRAMES
from nao_ros_common.conversions import stamp_to_seconds


class ContactsMessageError(ValueError):
    """A message that is not a valid contacts message (the text says why)."""


@dataclass(frozen=True)
class SoleContacts:
    """Contacts at ``t`` (s): per sole (left, right) the flag and the normal force (N)."""

    t: float
    contact: tuple[bool, bool]
    normal_force: tuple[float, float]


class ContactsMessage:
    """The contacts' JointState, one object refilled sample after sample."""

    def __init__(self):
        self.msg = JointState()
        self.msg.name = list(SOLE_FRAMES)

    def fill(self, contact: Sequence[bool], normal_force: Sequence[float],
             stamp: Time) -> JointState:
        """The message of per-sole (left, right) contact flags and normal forces (N)."""
        msg = self.msg
        msg.header.stamp = stamp
        # array('d') goes into the message as it is; a list is checked element by element.
        msg.position = array("d", [1.0 if c else 0.0 for c in contact])
        msg.effort = array("d", [float(f) for f in normal_force])
        return msg


def encode(contact: Sequence[bool], normal_force: Sequence[float], stamp: Time) -> JointState:
    """A new message of per-sole (left, right) contact flags and normal forces (N); see
    :class:`ContactsMessage`, which the estimator reuses."""
    return ContactsMessage().fill(contact, normal_force, stamp)


def decode(msg: JointState) -> SoleContacts:
    """The contacts a message carries.

    Raises:
        ContactsMessageError: other names, lengths, or flags that are not 0.0 / 1.0.
    """
    names = list(msg.name)
    if sorted(names) != sorted(SOLE_FRAMES):
        raise ContactsMessageError(f"names {names} are not {list(SOLE_FRAMES)}")
    position, effort = msg.position, msg.effort
    for field, values in (("position", position), ("effort", effort)):
        if len(values) != len(names):
            raise ContactsMessageError(
                f"{len(values)} {field} values for {len(names)} names")
    # Two values: plain floats, not numpy, at the rate of the estimator's messages.
    order = [names.index(s) for s in SOLE_FRAMES]
    flags = [float(position[i]) for i in order]
    forces = [float(effort[i]) for i in order]
    if not all(f in (0.0, 1.0) for f in flags):
        raise ContactsMessageError(f"contact flags {flags} must be 0.0 or 1.0")
    if not all(math.isfinite(f) for f in forces):
        raise ContactsMessageError("non-finite normal force")
    return SoleContacts(stamp_to_seconds(msg.header.stamp),
                        (flags[0] == 1.0, flags[1] == 1.0), (forces[0], forces[1]))
