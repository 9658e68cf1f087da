# recorder: parameters (schema in nao_recording/recorder_node.py; units in comments).
recorder:
  ros__parameters:
    output_dir: ""  # bag directory to create; empty = runs/<UTC timestamp>
    topics: ""  # topics to record, comma separated; empty = all topics
    exclude_topics: "/parameter_events"  # topics never recorded, comma separated
    discovery_period: 0.5  # period of the search for new topics [s]
    queue_depth: 1000  # subscription history depth per topic [messages]
    compression: "zstd"  # chunk compression
    compression_level: 1  # compressor level (zstd 1..19, lz4 0..16)
    chunk_size: 1048576  # uncompressed chunk size [bytes]
    max_chunk_age: 0.5  # an open chunk older than this is written (crash bound) [s]
    flush_period: 0.1  # period of the check for a chunk to write [s]
    poll_period: 0.01  # period of the batch take of every recorded topic (queue_depth must hold a topic's messages of one period) [s]
    fsync: false  # fsync after every chunk (survive power loss)
    min_free_space: 50.0  # refuse to start / stop cleanly below this free space [MB]
    status_period: 5.0  # period of the progress log line [s]
    # added to the niceness the node inherits, as nice -n does (lower runs first when the CPU is contended; negative needs root or CAP_SYS_NICE, else a warning and the inherited one)
    nice_adjustment: 5
