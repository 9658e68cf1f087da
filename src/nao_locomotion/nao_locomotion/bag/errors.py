"""Errors of the bag package: one base class, one subclass per failure a user must act on."""


class BagError(Exception):
    """Base class of every bag reading, writing or repair error."""


class BagWriteError(BagError):
    """The bag cannot be written (unwritable directory, disk full, closed writer)."""


class BagReadError(BagError):
    """The bag cannot be read (missing or truncated file, bad metadata)."""


class MessageDefinitionError(BagError):
    """A message type's definition (.msg) or type hash cannot be found."""
