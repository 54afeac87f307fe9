"""hierac's lean SAME_STEP vector env gives exactly what gymnasium's SyncVectorEnv gives; what it refuses."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import hierac
import hierac_envs  # noqa: F401
from hierac.vector import SameStepSyncVectorEnv


def _assert_same(a, b, where):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            _assert_same(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, tuple) or (isinstance(a, np.ndarray) and a.dtype == object):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{where}[{i}]")
    else:
        np.testing.assert_array_equal(a, b, err_msg=where)


@pytest.mark.parametrize("env_id", ["CartPole-v1", "hierac_envs/CatchingPoint-v0", "hierac_envs/Football3Level-v0"])
def test_same_step_vector_env_matches_gymnasium(env_id):
    fns = [lambda: gym.make(env_id)] * 3
    ours, theirs = SameStepSyncVectorEnv(fns), SyncVectorEnv(fns, autoreset_mode=AutoresetMode.SAME_STEP)
    _assert_same(ours.reset(seed=5), theirs.reset(seed=5), "reset")
    ours.action_space.seed(0)
    ended = 0
    for step in range(400):
        action = ours.action_space.sample()
        mine, reference = ours.step(action), theirs.step(action)
        _assert_same(mine, reference, f"step {step}")
        ended += int(np.sum(mine[2] | mine[3]))
    assert ended >= 3  # episode ends, with final_obs / final_info, were compared too
    ours.close()
    theirs.close()


def test_a_callable_that_returns_a_vector_env_is_refused_by_name():
    def make():
        return SyncVectorEnv([lambda: gym.make("CartPole-v1")] * 2)

    with pytest.raises(TypeError, match=r"the env callable returned a VectorEnv \('SyncVectorEnv'\) for env 0"):
        hierac.train(None, make, total_steps=256, seed=0, verbose=0, config=dict(n_steps=128))
    agent = hierac.train(None, make(), total_steps=256, seed=0, verbose=0, config=dict(n_steps=128))  # the instance
    assert agent.evaluate(make(), episodes=2)["episodes"] == 2


def test_hierac_env_ids_need_no_import() -> None:
    """``hierac.train(tree, "hierac_envs/Moving-v0")`` works in a fresh process that imported only hierac."""
    code = (
        "import sys, hierac\n"
        "assert 'hierac_envs' not in sys.modules and 'hierac.synthetic' not in sys.modules\n"
        "agent = hierac.train('moving', 'hierac_envs/Moving-v0', total_steps=64, seed=0, verbose=0,\n"
        "                     config={'n_envs': 2, 'n_steps': 32, 'n_minibatches': 1})\n"
        "print(agent.evaluate('hierac_envs/Moving-v0', episodes=2)['episodes'])\n"
        "from hierac.vector import make_env\n"
        "print(make_env('hierac_synthetic/Aim-v0').spec.id)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["2", "hierac_synthetic/Aim-v0"]
