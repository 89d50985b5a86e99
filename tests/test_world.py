"""World loading: the contract's fields, defaults and every refusal, each naming file and field."""

from __future__ import annotations

import json
import math

import pytest
from conftest import WORLDS

from spherebench.errors import WorldError
from spherebench.world import load_world, world_from_dict

BASE = {
    "boundary": {"center": [0, 0, 0], "radius": 10.0},
    "safety_rim": 0.3,
    "start": [-7.0, -5.0, -2.0],
    "goal": [7.0, 5.0, 3.0],
    "obstacles": [{"center": [0.0, 0.0, 0.0], "radius": 2.0}],
}


def write(tmp_path, data, name="w.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def with_(**changes):
    data = json.loads(json.dumps(BASE))
    for key, value in changes.items():
        data[key] = value
    return data


def test_defaults_and_name_from_stem(tmp_path):
    data = with_()
    del data["safety_rim"]
    world = load_world(write(tmp_path, data, "arena.json"))
    assert world.name == "arena"
    assert world.safety_rim == 0.0
    assert world.goal_tolerance == 0.02
    assert world.planners == {}


def test_round_trip_through_to_dict(tmp_path):
    world = load_world(write(tmp_path, with_(planners={"astar": {"step": 0.25}})))
    again = world_from_dict(world.to_dict())
    assert again.to_dict() == world.to_dict()
    assert again.planners == {"astar": {"step": 0.25}}


@pytest.mark.parametrize("name", ["single", "multi", "crowded"])
def test_shipped_worlds_load(name):
    world = load_world(WORLDS / f"{name}.json")
    assert world.boundary.radius == 10.0
    assert world.boundary.center == (0.0, 0.0, 0.0)
    assert 14.0 <= math.dist(world.start, world.goal) <= 22.0


@pytest.mark.parametrize("name", ["single", "multi", "crowded"])
def test_shipped_worlds_block_the_straight_line(name):
    from spherebench.geometry import motion_valid

    world = load_world(WORLDS / f"{name}.json")
    assert not motion_valid(world, world.start, world.goal)


BAD = [
    (with_(obstacle=[]), "obstacle: unknown key (did you mean 'obstacles'?); allowed keys are"),
    ({k: v for k, v in BASE.items() if k != "obstacles"}, "obstacles: is required but missing"),
    (with_(boundary={"center": [0, 0, 0], "radius": -1}), "boundary.radius: must be > 0"),
    (with_(boundary={"center": [0, 0], "radius": 10}), "boundary.center: must be a list of 3 numbers"),
    (with_(boundary={"center": [0, 0, 0], "radius": 10, "r": 1}), "boundary.r: unknown key"),
    (with_(start=[0, 0, "1"]), "start[2]: must be a number, got string '1'"),
    (with_(start=[0, 0, True]), "start[2]: must be a number, got boolean true"),
    (with_(goal=[1, 2]), "goal: must be a list of 3 numbers"),
    (with_(obstacles=[{"center": [5, 5, 5], "radius": 0}]), "obstacles[0].radius: must be > 0"),
    (
        with_(obstacles=[{"center": [5, 5, 5], "radius": 1}, {"center": [5, 5], "radius": 1}]),
        "obstacles[1].center: must be a list of 3 numbers",
    ),
    (with_(obstacles=[{"center": [5, 5, 5], "radius": 1, "colour": "red"}]), "obstacles[0].colour: unknown key"),
    (with_(obstacles={"center": [5, 5, 5]}), "obstacles: must be a list"),
    (with_(safety_rim=-0.1), "safety_rim: must be >= 0"),
    (with_(safety_rim=10.0), "safety_rim: 10.0 leaves no free space"),
    (with_(goal_tolerance=0), "goal_tolerance: must be > 0"),
    (with_(start=[0, 0, 0]), "start: [0.0, 0.0, 0.0] is inside obstacles[0]"),
    (with_(start=[-2.2, 0, 0]), "start: [-2.2, 0.0, 0.0] is inside obstacles[0] grown by the safety rim"),
    (with_(goal=[9.8, 0, 0]), "goal: [9.8, 0.0, 0.0] is outside the boundary"),
    (with_(goal=[11, 0, 0]), "goal: [11.0, 0.0, 0.0] is outside the boundary"),
    (with_(name=""), "name: must be a non-empty string"),
    (with_(planners=["astar"]), "planners: must be an object"),
    ([1, 2, 3], "the top level must be a JSON object"),
]


@pytest.mark.parametrize("data, expected", BAD, ids=[b[1][:40] for b in BAD])
def test_bad_fields_name_file_and_field(tmp_path, data, expected):
    path = write(tmp_path, data)
    with pytest.raises(WorldError) as caught:
        load_world(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ")
    assert expected in message
    assert "\n" not in message


@pytest.mark.parametrize(
    "text, expected",
    [
        ('{"boundary": ', "not valid JSON"),
        (json.dumps(BASE).replace("10.0", "NaN"), "not valid JSON: NaN is not a number JSON allows"),
        (json.dumps(BASE).replace("10.0", "Infinity"), "Infinity is not a number JSON allows"),
        (json.dumps(BASE).replace("10.0", "1e999"), "boundary.radius: must be a finite number"),
        ("", "not valid JSON"),
    ],
)
def test_bad_json(tmp_path, text, expected):
    path = write(tmp_path, text)
    with pytest.raises(WorldError, match=None) as caught:
        load_world(path)
    assert expected in str(caught.value)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(WorldError, match="no such file"):
        load_world(tmp_path / "nope.json")
    with pytest.raises(WorldError, match="is a directory"):
        load_world(tmp_path)


def test_api_world_may_hold_an_invalid_start():
    # built in code with check_points=False, a planner must answer with a status, not the loader
    data = with_(start=[0, 0, 0])
    world = world_from_dict(data, check_points=False)
    assert world.start == (0.0, 0.0, 0.0)
