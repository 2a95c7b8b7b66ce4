"""A lost answer is asked for again; a missing or silent service ends in a clear error."""
import pytest
from rclpy.task import Future

from hk_common.service_call import ServiceTimeout, call_idempotent


class LossyClient:
    """Answers request k only if k is not in ``lost``; ready after ``ready_after`` polls."""

    srv_name = "/hk/hk_h1/get_parameters"

    def __init__(self, lost=(), ready_after=0):
        self.lost, self.ready_after = set(lost), ready_after
        self.sent, self.pending, self.polls = [], [], 0

    def service_is_ready(self):
        self.polls += 1
        return self.polls > self.ready_after

    def call_async(self, request):
        future = Future()
        if len(self.sent) not in self.lost:
            self.pending.append((future, f"answer to {request}"))
        self.sent.append(request)
        return future

    def remove_pending_request(self, future):
        assert not future.done()

    def spin_once(self, seconds):
        while self.pending:
            future, answer = self.pending.pop()
            future.set_result(answer)


def test_a_lost_answer_is_asked_for_again():
    client = LossyClient(lost={0, 1}, ready_after=3)
    assert call_idempotent(client, "req", client.spin_once, timeout=5.0, resend_after=0.05) == "answer to req"
    assert client.sent == ["req"] * 3


def test_an_answer_at_once_is_sent_once():
    client = LossyClient()
    assert call_idempotent(client, "req", client.spin_once, timeout=5.0) == "answer to req"
    assert client.sent == ["req"]


def test_a_silent_service_times_out_with_its_name():
    client = LossyClient(lost=range(1000))
    with pytest.raises(ServiceTimeout, match="get_parameters did not answer within 0.2 s"):
        call_idempotent(client, "req", client.spin_once, timeout=0.2, resend_after=0.05)
    assert len(client.sent) >= 2


def test_a_service_never_discovered_is_named():
    client = LossyClient(ready_after=10**9)
    with pytest.raises(ServiceTimeout, match="no such node or service: /hk/hk_h1/get_parameters"):
        call_idempotent(client, "req", lambda s: None, timeout=0.1)
