"""The notebook tests' kernel-channel waits (tests/conftest.py): a missed
zmq wake-up costs one poll slice, not the whole cell timeout."""
import asyncio
from queue import Empty

import pytest

from conftest import POLL_SLICE, _sliced_get_msg


class FakeChannel:
    """A channel on a simulated clock whose message arrives at ``arrive``.

    Like pyzmq's asyncio poll (zmq/_future.py), a poll that misses the
    wake-up sleeps its whole timeout and then returns the message it finds
    waiting; ``missed`` polls miss theirs."""

    def __init__(self, arrive, missed):
        self.now, self.arrive, self.missed, self.polls = 0.0, arrive, missed, 0

    def clock(self):
        return self.now

    async def get_msg(self, timeout=None):
        self.polls += 1
        assert timeout is not None, "every slice has a timeout"
        if self.polls <= self.missed:  # wake-up missed: wait it all out, then find the message
            self.now += timeout
            if self.now >= self.arrive:
                return {"msg": "reply"}
            raise Empty
        if self.now + timeout >= self.arrive:
            self.now = max(self.now, self.arrive)
            return {"msg": "reply"}
        self.now += timeout
        raise Empty


def wait(channel, timeout, rescued):
    return asyncio.run(_sliced_get_msg(channel.get_msg, rescued, clock=channel.clock)(timeout=timeout))


def test_missed_wakeup_costs_one_slice_not_the_timeout():
    # unsliced, this wait would return at t = 600 (the stall seen in the suite)
    ch, rescued = FakeChannel(arrive=0.3, missed=1), []
    assert wait(ch, 600.0, rescued) == {"msg": "reply"}
    assert ch.now == pytest.approx(POLL_SLICE)
    assert len(rescued) == 1


def test_prompt_message_is_not_counted_as_rescued():
    ch, rescued = FakeChannel(arrive=2.5, missed=0), []
    assert wait(ch, 600.0, rescued) == {"msg": "reply"}
    assert ch.now == pytest.approx(2.5) and rescued == []


def test_timeout_is_kept_over_the_slices():
    ch, rescued = FakeChannel(arrive=1e9, missed=0), []
    with pytest.raises(Empty):
        wait(ch, 3.5, rescued)
    assert ch.now == pytest.approx(3.5)
    assert ch.polls == 4  # 1 + 1 + 1 + 0.5


def test_no_timeout_waits_on_in_slices():
    ch, rescued = FakeChannel(arrive=7.2, missed=3), []
    assert wait(ch, None, rescued) == {"msg": "reply"}
    assert ch.now == pytest.approx(7.2)
