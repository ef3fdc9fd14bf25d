import pytest

from sim_envs.goals import GOAL_SETS, GRID_3X3, goal_name, parse_goal, resolve_goals


@pytest.mark.parametrize("form", [(1, 2), [1, 2], "r1c2", "1,2", " 1, 2 ", "R1C2"])
def test_parse_goal_forms(form):
    assert parse_goal(form) == (1, 2)


def test_goal_name_roundtrip():
    for g in GRID_3X3:
        assert parse_goal(goal_name(g)) == g
    assert goal_name((3, 3)) == "r3c3"


def test_unknown_goal_lists_valid_ones():
    with pytest.raises(ValueError, match="r0c0, r0c1.*r2c2"):
        parse_goal("r3c0")
    with pytest.raises(ValueError, match="valid goals"):
        parse_goal("banana")


def test_resolve_goals():
    assert resolve_goals("all") == GRID_3X3
    assert resolve_goals("corners") == [(0, 0), (0, 2), (2, 0), (2, 2)]
    assert resolve_goals("r0c0,r2c2") == [(0, 0), (2, 2)]
    assert resolve_goals("0,0;1,1") == [(0, 0), (1, 1)]
    assert resolve_goals([(1, 1), "r0c1"]) == [(1, 1), (0, 1)]
    assert resolve_goals((1, 1)) == [(1, 1)]
    for name, goals in GOAL_SETS.items():
        assert resolve_goals(name) == goals
    with pytest.raises(ValueError):
        resolve_goals("nonsense_set")
    with pytest.raises(ValueError):
        resolve_goals([(0, 0), (5, 5)])
