from rcm_hil.recording.loss import SeqGapCounter, StreamCount, total_lost


def test_gaps_count_as_lost_and_late_arrivals_fill_them():
    counter = SeqGapCounter()
    for seq in (0, 1, 4, 5):
        counter.add("/a", seq)
    assert counter.counts() == {"/a": StreamCount(received=4, lost=2)}
    counter.add("/a", 2)  # late, not lost after all
    assert counter.counts()["/a"] == StreamCount(received=5, lost=1)


def test_messages_before_the_first_one_received_count_as_lost():
    counter = SeqGapCounter()
    counter.add("/late-join", 10)
    assert counter.counts()["/late-join"] == StreamCount(received=1, lost=10)


def test_ranges_count_every_frame_and_streams_are_separate():
    counter = SeqGapCounter()
    counter.add("/can/frames/can0/1", 0, 3)
    counter.add("/can/frames/can0/1", 5, 2)
    counter.add("/can/frames/can0/2", 0, 1)
    assert counter.counts() == {
        "/can/frames/can0/1": StreamCount(5, 2),
        "/can/frames/can0/2": StreamCount(1, 0),
    }
    assert total_lost(counter.counts()) == 2


def test_a_stream_joined_late_counts_from_its_first_message():
    # A bus member's frames from before the recorder joined the bus were not sent to it.
    counter = SeqGapCounter()
    counter.join("/can/frames/bench/7", 10)
    counter.add("/can/frames/bench/7", 10, 2)
    counter.join("/can/frames/bench/7", 14)  # no effect once counting: 12 and 13 are lost
    counter.add("/can/frames/bench/7", 14, 1)
    assert counter.counts()["/can/frames/bench/7"] == StreamCount(received=3, lost=2)
