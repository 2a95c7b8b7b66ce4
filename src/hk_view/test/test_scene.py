"""The 3D scene: what each topic sends, read back through the schemas it is served and recorded with."""
import math

import pytest

from hk_common.task import TaskConfig
from hk_sim.config import SimConfig
from hk_view.decode import decode
from hk_view.scene import SCENE, TF, TRACE, SceneBuilder, schema_of


def read(messages) -> dict:
    """{topic: decoded message} of one flush (each topic at most once)."""
    topics = [t for t, _ in messages]
    assert len(topics) == len(set(topics))
    return {t: decode(*schema_of(t)[::2], data) for t, data in messages}


def entity_ids(update) -> list[str]:
    return [e.id for e in update.entities]


def test_the_first_flush_sends_the_world_the_trace_and_the_pose():
    b = SceneBuilder(SimConfig(obstacles_on=True), TaskConfig())
    b.add(0, 1.0, -2.0, 0.5)
    out = read(b.flush(123_000_000_456))
    assert entity_ids(out[SCENE]) == ["arena", "goal/0", "goal/1", "goal/2", "goal/3", "robot"]
    arena = out[SCENE].entities[0]
    assert len(arena.cubes) == 8                             # four walls, the variant's four boxes
    assert (arena.cubes[4].pose.position.x, arena.cubes[4].size.x) == (-10.0, 3.0)
    goal = out[SCENE].entities[1]
    assert goal.cylinders[0].size.x == 2 * TaskConfig().reach_radius
    assert goal.texts[0].text == "goal 0 (active)" and out[SCENE].entities[2].texts[0].text == "goal 1"
    assert out[SCENE].entities[-1].frame_id == "base_link" and out[SCENE].entities[-1].frame_locked
    (tf,) = out[TF].transforms
    assert (tf.parent_frame_id, tf.child_frame_id) == ("world", "base_link")
    assert (tf.translation.x, tf.translation.y) == (1.0, -2.0)
    assert math.isclose(2 * math.atan2(tf.rotation.z, tf.rotation.w), 0.5)
    assert (tf.timestamp.seconds, tf.timestamp.nanos) == (123, 456)
    assert entity_ids(out[TRACE]) == ["trace/0"]
    assert read(b.flush(0)) == {}                            # nothing new: nothing sent


@pytest.mark.parametrize("robot, cubes, cylinders", [("nimm4", 1, 4), ("hexapod", 7, 0), ("nimm2", 1, 2)])
def test_the_robot_is_drawn_as_its_body(robot, cubes, cylinders):
    b = SceneBuilder(SimConfig(robot=robot), TaskConfig())
    b.add(0, 0.0, 0.0, 0.0)
    body = read(b.flush(0))[SCENE].entities[-1]
    assert (body.id, len(body.cubes), len(body.cylinders), len(body.arrows)) == ("robot", cubes, cylinders, 1)


def test_the_trace_is_the_last_minute_unbroken_and_old_segments_are_deleted():
    b = SceneBuilder(SimConfig(), TaskConfig(), trace_steps=600, segment_steps=10)
    live: dict[str, list] = {}
    for step in range(1500):
        b.add(step, step * 0.01, math.sin(step / 50), 0.0)
        update = read(b.flush(step)).get(TRACE)
        if update:
            for e in update.entities:
                live[e.id] = [(p.x, p.y) for p in e.lines[0].points]
            for d in update.deletions:
                del live[d.id]
    steps = sorted(round(x * 100) for points in live.values() for x, _ in points)
    assert steps[0] <= 1499 - 600 and steps[0] > 1499 - 600 - 10 and steps[-1] == 1499
    assert set(range(steps[0], 1500)) <= set(steps)
    ordered = sorted(live, key=lambda i: int(i.split("/")[1]))
    for a, c in zip(ordered, ordered[1:]):
        assert live[a][-1] == live[c][0]                      # each segment ends where the next begins


def test_the_active_goal_and_a_new_subscriber_send_the_world_again():
    b = SceneBuilder(SimConfig(), TaskConfig(), refresh_steps=100)
    b.add(0, 0.0, 0.0, 0.0)
    b.flush(0)
    b.add(1, 0.1, 0.0, 0.0)
    assert SCENE not in read(b.flush(1))
    b.set_active(2)
    b.add(2, 0.2, 0.0, 0.0)
    scene = read(b.flush(2))[SCENE]
    assert [e.texts[0].text for e in scene.entities if e.id.startswith("goal")][2] == "goal 2 (active)"
    b.refresh()                                               # a client that joins: the world and the whole trace
    out = read(b.flush(3))
    assert SCENE in out and entity_ids(out[TRACE]) == ["trace/0"]
    for step in range(3, 103):
        b.add(step, 0.0, 0.0, 0.0)
        sent = read(b.flush(step))
        assert (SCENE in sent) == (step == 102)                 # every refresh_steps steps, for late joiners


def test_skipped_repeated_and_old_steps():
    b = SceneBuilder(SimConfig(), TaskConfig(), segment_steps=10)
    b.add(0, 0.0, 0.0, 0.0)
    b.add(35, 3.5, 0.0, 0.0)                                  # a live viewer may skip steps: the line goes on
    b.add(35, 9.0, 9.0, 0.0)
    b.add(20, 9.0, 9.0, 0.0)
    out = read(b.flush(0))
    assert entity_ids(out[TRACE]) == ["trace/0", "trace/3"]
    assert [p.x for p in out[TRACE].entities[0].lines[0].points] == [0.0, 3.5]
    assert out[TF].transforms[0].translation.x == 3.5


def test_bad_sizes_are_refused():
    for bad in ({"trace_steps": 0}, {"segment_steps": 0}, {"refresh_steps": -1}):
        with pytest.raises(ValueError):
            SceneBuilder(SimConfig(), TaskConfig(), **bad)
