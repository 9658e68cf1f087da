"""Recording: rosbag2-compatible MCAP bags (write, read, repair), without ROS.

A bag is a directory holding ``<name>_0.mcap`` (MCAP profile ``ros2``, ``ros2msg``
schemas, CDR messages, chunked and compressed) and ``metadata.yaml`` (rosbag2 version 9).
"""

from nao_locomotion.bag.bag_writer import BagWriter, storage_file_name
from nao_locomotion.bag.errors import BagError, BagReadError, BagWriteError, MessageDefinitionError
from nao_locomotion.bag.metadata import BagMetadata, TopicInfo, read_metadata, write_metadata
from nao_locomotion.bag.playback import PlaybackClock
from nao_locomotion.bag.qos import QosProfile, dump_profiles, parse_profiles, playback_profile
from nao_locomotion.bag.reader import BagMessage, BagReader
from nao_locomotion.bag.repair import RepairReport, repair_bag

__all__ = [
    "BagError", "BagMessage", "BagMetadata", "BagReadError", "BagReader", "BagWriteError",
    "BagWriter", "MessageDefinitionError", "PlaybackClock", "QosProfile", "RepairReport",
    "TopicInfo",
    "dump_profiles", "parse_profiles", "playback_profile", "read_metadata", "repair_bag",
    "storage_file_name", "write_metadata",
]
