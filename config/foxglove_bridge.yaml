# foxglove_bridge: parameters (schema in nao_recording/foxglove_bridge_node.py; units in comments).
foxglove_bridge:
  ros__parameters:
    address: "127.0.0.1"  # interface to listen on (0.0.0.0: every interface)
    port: 8765  # TCP port of the WebSocket server (0: any free port)
    topics: ""  # allow-list: topic names or glob patterns, comma separated; empty = every topic
    exclude_topics: "/parameter_events,/rosout"  # topics never bridged (names or globs), comma separated
    discovery_period: 1.0  # period of the search for new topics [s]
    poll_period: 0.02  # period of the forwarding of received messages [s (wall)]
    queue_depth: 100  # messages kept per topic between two polls [messages]
