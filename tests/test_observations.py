"""Observations beyond a Box: the flattening plan, batched and single observations, training and reloading."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import hierac
from hierac.observations import ObsEncoder, ObservationSpaceError, batch_of_one

STATE = spaces.Box(-1.0, 1.0, (3,), np.float32)


def test_platform_style_tuple_keeps_a_large_counter_as_one_scaled_input():
    encoder = ObsEncoder.for_space(spaces.Tuple((STATE, spaces.Discrete(200))))
    assert encoder.size == 4  # not 3 + 200
    rows = encoder((np.zeros((2, 3), np.float32), np.array([0, 199])))
    assert rows[:, 3].tolist() == [0.0, 1.0]


def test_small_discrete_parts_and_whole_discrete_observations_are_one_hot():
    encoder = ObsEncoder.for_space(spaces.Dict({"gear": spaces.Discrete(3, start=1), "state": STATE}))
    assert [p["kind"] for p in encoder.parts] == ["one_hot", "box"]  # Dict keys in gymnasium's sorted order
    row = encoder({"gear": np.int64(2), "state": np.ones(3, np.float32)}, batched=False)
    assert row.tolist() == [[0.0, 1.0, 0.0, 1.0, 1.0, 1.0]]
    assert ObsEncoder.for_space(spaces.Discrete(500)).size == 500  # a state index (Taxi)
    md = ObsEncoder.for_space(spaces.MultiDiscrete([2, 3]))
    assert md(np.array([[1, 2]])).tolist() == [[0, 1, 0, 0, 1]]
    assert ObsEncoder.for_space(spaces.MultiBinary(4)).size == 4


def test_nested_spaces_batched_and_single_agree_and_the_mask_is_no_input():
    space = spaces.Dict({
        "action_mask": spaces.MultiBinary(2),
        "observation": spaces.Tuple((STATE, spaces.Dict({"steps": spaces.Discrete(100), "on": spaces.MultiBinary(1)}))),
    })  # fmt: skip
    encoder = ObsEncoder.for_space(space)
    assert encoder.size == 3 + 1 + 1
    space.seed(0)
    samples = [space.sample() for _ in range(3)]
    batch = gym.vector.utils.concatenate(space, samples, gym.vector.utils.create_empty_array(space, 3))
    single = np.concatenate([encoder(s, batched=False) for s in samples])
    np.testing.assert_array_equal(encoder(batch), single)
    np.testing.assert_array_equal(encoder(batch_of_one(samples[0])), single[:1])
    np.testing.assert_array_equal(encoder(batch_of_one(samples[0], copies=4)), np.repeat(single[:1], 4, 0))


@pytest.mark.parametrize("bad", [spaces.Text(4), spaces.Sequence(spaces.Discrete(2)), spaces.Graph(STATE, None)])
def test_spaces_without_a_fixed_size_are_named(bad):
    with pytest.raises(ObservationSpaceError, match=r"observation\['x'\]\[1\] is (Text|Sequence|Graph)"):
        ObsEncoder.for_space(spaces.Dict({"x": spaces.Tuple((STATE, bad))}))


class _CounterTask(gym.Env):
    """One step; a Tuple observation (a state Box and a Discrete(200) counter): choose the sign of state[0]."""

    observation_space = spaces.Tuple((spaces.Box(-1.0, 1.0, (2,), np.float32), spaces.Discrete(200)))
    action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._state = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        return (self._state, int(self.np_random.integers(200))), {}

    def step(self, action):
        success = bool(action == int(self._state[0] > 0))
        return (self._state, 0), float(success), True, False, {"success": success}


def test_a_tuple_observation_env_trains_saves_and_reloads(tmp_path):
    config = dict(n_envs=4, n_steps=32, learning_rate=3e-3, n_epochs=4, hidden_sizes=(16,))
    agent = hierac.train(None, _CounterTask, total_steps=4_000, seed=0, config=config, verbose=0)
    assert agent.obs_size == 3
    assert agent.evaluate(_CounterTask, episodes=100, seed=1)["success_rate"] >= 0.9
    agent.save(tmp_path / "agent.pt")
    loaded = hierac.load_agent(tmp_path / "agent.pt")
    obs, _ = _CounterTask().reset(seed=3)
    assert loaded.act(obs) == agent.act(obs)
