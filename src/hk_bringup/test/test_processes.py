"""The domain locks of graph runs: one supervisor per domain, and tools find the running graphs by them."""
import pytest

from hk_bringup.processes import DomainLock, GraphError, running_graphs


def test_a_held_domain_names_its_run_and_is_not_given_twice(tmp_path):
    lock = DomainLock(None, tmp_path / "run")
    try:
        assert (lock.domain_id, str((tmp_path / "run").resolve())) in running_graphs()
        with pytest.raises(GraphError, match=f"ROS_DOMAIN_ID {lock.domain_id} is in use"):
            DomainLock(lock.domain_id)
        other = DomainLock(None, tmp_path / "other")       # the next free one
        assert other.domain_id != lock.domain_id
        other.release()
    finally:
        lock.release()
    assert lock.domain_id not in {d for d, _ in running_graphs()}
