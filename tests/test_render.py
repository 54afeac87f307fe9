"""GIFs of greedy episodes: the caption names the executed path through the tree and its parameters."""

from pathlib import Path

import gymnasium as gym
import numpy as np
from PIL import Image

import hierac
import hierac_envs  # noqa: F401
from hierac.render import describe_action, render_episode
from hierac.spaces import make_codec

TREES = Path(__file__).resolve().parents[1] / "action_trees"


def test_describe_action_follows_the_path_and_rescales_its_parameters():
    tree = hierac.load_tree(TREES / "football_3level.yaml")
    codec = make_codec(tree, tree.to_space())
    action = (np.int64(1), (np.int64(0), np.array([25.0, -90.0], dtype=np.float32)))  # ball > kick(25, -90)
    path, params = describe_action(codec.layout, *codec.decode(action))
    assert path == "ball > kick"
    assert params == {"power": 25.0, "direction": -90.0}
    path, params = describe_action(codec.layout, *codec.decode((np.int64(1), (np.int64(1), np.int64(2)))))
    assert (path, params) == ("ball > shoot > right", {})


def test_render_episode_of_the_three_level_task_writes_one_frame_per_step(tmp_path):
    env_id = "hierac_envs/Football3Level-v0"
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    obs_size, frame_height = env.observation_space.shape[0], env.render().shape[0]
    env.close()
    agent = hierac.Agent(hierac.load_tree(TREES / "football_3level.yaml"), obs_size, hierac.HPPOConfig())
    result = render_episode(agent, env_id, tmp_path / "gifs" / "ep.gif", seed=2, max_steps=6, fps=5)
    assert result["frames"] == 7 and result["steps"] == 6 and result["success"] is None  # cut short
    with Image.open(tmp_path / "gifs" / "ep.gif") as gif:
        assert gif.n_frames == 7 and gif.info["duration"] == 200
        assert gif.height > frame_height  # the caption strip under the env's frame
