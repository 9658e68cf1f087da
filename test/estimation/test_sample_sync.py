"""Matching sensor streams into samples by stamp."""

from nao_locomotion.estimation import SampleSynchronizer

KEYS = ("joints", "imu", "left", "right")


def test_interleaved_batches_are_matched_in_order():
    sync = SampleSynchronizer(KEYS, tolerance=1e-4)
    stamps = [0.002 * k for k in range(1, 11)]
    out = []
    for key in ("joints", "left", "imu", "right"):   # a whole batch per stream
        for t in stamps:
            out += sync.add(key, t, (key, t))
    assert [s.t for s in out] == stamps
    assert all(s.messages["imu"] == ("imu", s.t) for s in out)
    assert sync.dropped == 0


def test_incomplete_instant_is_dropped_when_a_later_one_completes():
    sync = SampleSynchronizer(KEYS, tolerance=1e-4)
    for key in KEYS:
        if key != "imu":
            sync.add(key, 0.002, key)
    assert sync.newest("imu") is None
    out = []
    for key in KEYS:
        out += sync.add(key, 0.004, key)
    assert [s.t for s in out] == [0.004]
    assert sync.dropped == 1
    assert sync.add("imu", 0.002, "late") == []   # older than what was emitted


def test_stamps_within_tolerance_match():
    sync = SampleSynchronizer(("a", "b"), tolerance=5e-4)
    sync.add("a", 1.0, "a")
    out = sync.add("b", 1.0003, "b")
    assert len(out) == 1 and out[0].t == 1.0


def test_a_silent_stream_keeps_the_buffers_bounded_and_recovers():
    sync = SampleSynchronizer(KEYS, tolerance=1e-4, depth=50)
    for k in range(1000):   # the IMU is silent
        for key in ("joints", "left", "right"):
            assert sync.add(key, 0.002 * k, key) == []
    assert sync.newest("joints") == 0.002 * 999
    assert len(sync._streams["joints"].stamps) == 50
    out = []
    for key in KEYS:   # everything flows again
        out += sync.add(key, 2.0, key)
    assert [s.t for s in out] == [2.0]
    assert sync.dropped == 1000
