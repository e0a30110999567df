"""Kinematic rehearsals of straight tool moves: a move the arm can follow passes, one past the
arm's reach or from a joint at its stop does not."""

from __future__ import annotations

import numpy as np

from robot import World
from robot.manipulation import rehearse_moves
from robot.planning import ResolvedRate, arm_chain


def test_a_move_the_arm_follows_passes_one_it_cannot_does_not() -> None:
    world = World("manip", seed=0, realism="ideal", use_gl=False)
    rr = ResolvedRate(arm_chain(world))
    q = world.home_configuration()
    T0 = rr.chain.ee_pose(q)[0]
    ok = rehearse_moves(rr, q, [np.array([0.05, 0.0, 0.0]), np.array([0.0, 0.0, -0.05])])
    assert ok.ok(), ok
    T1 = rr.chain.ee_pose(ok.q_end_rad)[0]
    assert np.allclose(T1[:3, 3], T0[:3, 3] + [0.05, 0.0, -0.05], atol=0.003)
    assert len(ok.path_rad) > 10 and np.allclose(ok.path_rad[0], q)
    # Two metres out: the tool cannot follow its line.
    far = rehearse_moves(rr, q, [np.array([2.0, 0.0, 0.0])])
    assert not far.ok() and far.off_line_m > 0.1
    # A joint already at its stop has no margin.
    q_stop = q.copy()
    q_stop[4] = rr.chain.q_upper[4]
    stop = rehearse_moves(rr, q_stop, [np.array([0.0, 0.0, 0.01])])
    assert stop.margin_rad < 0.05 and not stop.ok()
