"""Product nodes: every child acts. Loading, errors, spaces, codecs, conditioning, the policy's active paths,
H-PPO's per-node ratios, drawing, and the baselines' refusal."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

import hierac
from hierac import ActionTree, HPPOConfig, HybridActorCritic, TreeError, TreeSpaceMismatch, load_tree, make_codec
from hierac.plot import draw_tree, format_tree
from hierac.render import describe_action
from hierac.spaces import Layout

# an arm and its gripper act together; the arm either reaches (x, y) or waits
ROBOT = load_tree("""
name: robot
root:
  kind: product
  children:
    arm:
      kind: discrete
      options:
        reach: {kind: continuous, params: {x: [-1, 1], y: [0, 2]}}
        wait: null
    gripper: {kind: discrete, options: {open: null, close: null}}
    wrist: {kind: continuous, params: {angle: [-3, 3]}}
""")

# a product below a choice: drive = steer and throttle at once
CAR = load_tree("""
name: car
conditioning: parent
root:
  kind: discrete
  options:
    drive:
      kind: product
      space: dict
      children:
        steer: {kind: continuous, params: {angle: [-1, 1]}}
        gear: {kind: discrete, options: {low: null, high: null}}
    park: null
""")


def test_product_trees_load_round_trip_and_list_their_children():
    for tree in (ROBOT, CAR):
        assert load_tree(tree.to_yaml()) == tree
    assert [n.name for n in ROBOT.nodes] == ["action", "arm", "reach", "gripper", "wrist"]
    assert [n.name for n in ROBOT.head_nodes] == ["arm", "reach", "gripper", "wrist"]
    assert ROBOT.nodes[0].kind == "product" and ROBOT.nodes[0].size == 3 and not ROBOT.nodes[0].has_head
    assert ROBOT.nodes[3].path == "root.children.gripper"
    assert "product" in str(ActionTree.model_json_schema())


def test_to_space_is_a_tuple_or_a_dict():
    box = spaces.Box(np.array([-1, 0], np.float32), np.array([1, 2], np.float32))
    arm = spaces.OneOf([box, spaces.Box(0, 0, (0,), np.float32)])
    assert ROBOT.to_space() == spaces.Tuple((arm, spaces.Discrete(2), spaces.Box(-3.0, 3.0, (1,), np.float32)))
    drive = spaces.Dict({"steer": spaces.Box(-1.0, 1.0, (1,), np.float32), "gear": spaces.Discrete(2)})
    assert CAR.to_space() == spaces.OneOf([drive, spaces.Box(0, 0, (0,), np.float32)])


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        ("root: {kind: product, children: {}}", "root.children", "must not be empty"),
        ("root: {kind: product, children: {a: null}}", "root.children.a", "valid dictionary"),
        ("root: {kind: product, children: {a: {kind: all}}}", "root.children.a", "expected 'discrete', 'continuous'"),
        ("root: {kind: product, children: {a: {kind: continuous, params: {p: [1, 0]}}}}",
         "root.children.a.params.p", "low < high"),
        ("root: {kind: product, conditioning: parent, children: {a: {kind: discrete, options: {x: null}}}}",
         "root", "no head to condition"),
        ("root: {kind: product, children: {a: {kind: discrete, options: {x: null}, conditioning: parent}}}",
         "tree", "root.children.a: `conditioning: parent` needs a discrete node"),
        ("root: {kind: product, space: multi_binary, children: {a: {kind: discrete, options: {x: null}}}}",
         "root", "child 'a' is not"),
        ("root: {kind: product, space: list, children: {a: {kind: discrete, options: {x: null}}}}",
         "root.space", "'tuple', 'dict'"),
    ],
)  # fmt: skip
def test_malformed_product_nodes_name_the_path(text, where, what):
    with pytest.raises(TreeError) as error:
        load_tree("name: t\n" + text)
    line = next(line for line in str(error.value).splitlines() if line.startswith(f"  {where}:"))
    assert what in line, str(error.value)


def test_conditioning_passes_through_a_product_node_to_the_choice_above():
    steer, gear = CAR.nodes[2], CAR.nodes[3]
    assert steer.condition == 0 and gear.condition == 0  # both see the root's choice, not the product's
    policy = HybridActorCritic(CAR, 3, HPPOConfig(hidden_sizes=(8,)))
    assert policy.heads["gear"].logits.in_features == 8 + 2
    assert ROBOT.nodes[1].condition is None  # no discrete node above the root product


def test_codec_round_trips_every_product_form():
    for tree, space in [(ROBOT, ROBOT.to_space()), (CAR, CAR.to_space()),
                        (load_tree({"name": "t", "root": {**ROBOT.to_dict()["root"], "space": "dict"}}),
                         ROBOT.to_space())]:  # fmt: skip
        codec = make_codec(tree, space)
        space.seed(0)
        for _ in range(50):
            action = space.sample()
            again = codec.encode(*codec.decode(action))
            assert space.contains(again)
            assert np.array_equal(codec.decode(again)[0], codec.decode(action)[0])
            np.testing.assert_allclose(codec.decode(again)[1], codec.decode(action)[1], atol=1e-5)
        batch = codec.encode_batch(*map(np.stack, zip(*[codec.decode(space.sample()) for _ in range(4)])))
        assert gym.vector.utils.batch_space(space, 4).contains(batch)


def test_a_dict_env_space_fits_by_key_and_a_wrong_child_is_named():
    drive = spaces.Dict({"gear": spaces.Discrete(2), "steer": spaces.Box(-1.0, 1.0, (1,), np.float32)})
    make_codec(CAR, spaces.OneOf([drive, spaces.Box(0, 0, (0,), np.float32)]))
    wrong = spaces.Dict({"gear": spaces.Discrete(3), "steer": spaces.Box(-1.0, 1.0, (1,), np.float32)})
    with pytest.raises(TreeSpaceMismatch, match=r"node 'gear' \(root.options.drive.children.gear, discrete\)"):
        make_codec(CAR, spaces.OneOf([wrong, spaces.Box(0, 0, (0,), np.float32)]))
    with pytest.raises(TreeSpaceMismatch, match=r"node 'action' \(root, product\).*the env has Tuple\(Discrete"):
        make_codec(ROBOT, spaces.Tuple((spaces.Discrete(2), spaces.Discrete(2))))


def test_every_child_of_an_active_product_node_is_active():
    policy = HybridActorCritic(CAR, 3, HPPOConfig(hidden_sizes=(8,)))
    layout = policy.layout
    discrete = torch.tensor([[0, 1], [1, 0]])  # columns: action, gear; drive then park
    out = policy(torch.zeros(2, 3), None, discrete, torch.zeros(2, layout.n_continuous))
    assert out.log_prob.shape == (2, 3)  # heads: action, steer, gear (the product has none)
    assert out.active.tolist() == [[True, True, True], [True, False, False]]
    robot = HybridActorCritic(ROBOT, 3, HPPOConfig(hidden_sizes=(8,)))
    active = robot.active(torch.tensor([[0, 1], [1, 0]]))  # columns: arm, gripper
    assert active.tolist() == [[True, True, True, True], [True, False, True, True]]


class _RobotTask(gym.Env):
    """One step: the observation's sign says which gripper state and which arm option win; reward per part."""

    def __init__(self):
        self.observation_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = ROBOT.to_space()

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._sign = int(self.np_random.integers(2))
        return np.array([2.0 * self._sign - 1.0], np.float32), {}

    def step(self, action):
        (arm, _), gripper, wrist = action
        reward = float(arm == self._sign) + float(gripper == self._sign) - abs(float(wrist[0]) - 1.0) / 6.0
        return np.array([0.0], np.float32), reward, True, False, {"success": reward > 1.8}


def test_hppo_trains_a_product_tree_with_per_node_ratios():
    config = dict(n_envs=4, n_steps=32, learning_rate=3e-3, n_epochs=4, hidden_sizes=(16,))
    agent = hierac.train(ROBOT, _RobotTask, total_steps=6_000, seed=0, config=config, verbose=0)
    last = agent.history[-1]
    assert {"approx_kl/arm", "approx_kl/reach", "approx_kl/gripper", "approx_kl/wrist"} <= set(last)
    assert "approx_kl/action" not in last  # the product node has no head, so no ratio
    assert all(abs(m["first_ratio_max_dev"]) < 1e-5 for m in agent.history)
    assert agent.evaluate(_RobotTask, episodes=50, seed=1)["mean_return"] > 1.5


def test_text_drawing_and_captions_show_product_nodes(tmp_path):
    text = format_tree(CAR)
    assert "drive: product, all 2 act (dict), conditioned on parent" not in text  # the product has no head
    assert "├── drive: product, all 2 act (dict)" in text and "│   ├── steer: continuous" in text
    assert text.splitlines()[0] == "car: 3 levels, 3 heads"
    out = draw_tree(CAR, tmp_path / "car.png")
    assert out.stat().st_size > 1000
    layout = Layout(ROBOT)
    row = (np.array([0, 1]), np.array([1.0, -1.0, 0.0], np.float32))
    assert describe_action(layout, *row) == ("arm=reach + gripper=close + wrist", {"x": 1.0, "y": 0.0, "angle": 0.0})
    assert describe_action(Layout(CAR), np.array([0, 1]), np.zeros(1, np.float32))[0] == "drive > (steer + gear=high)"


@pytest.mark.parametrize("algo", ["dqn", "pdqn", "paddpg"])
def test_baselines_refuse_product_trees_clearly(algo):
    with pytest.raises(ValueError, match=r"needs a two-level tree .* is a product node: use algo='hppo'"):
        hierac.train(ROBOT, _RobotTask, total_steps=100, seed=0, algo=algo, verbose=0)
