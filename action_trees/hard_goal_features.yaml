# HardGoalFeatures-v0's tree, hard_goal.yaml's: the same env with the three features that MP-DQN and HyAR
# add to the state for their agents (hierac_envs.goal.added_features).
name: hard_goal_features
root:
  kind: discrete
  name: action
  options:
    kick_to: {kind: continuous, params: {x: [0.0, 40.0], y: [-15.0, 15.0]}}
    shoot_left_1: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_left_2: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_left_3: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_left_4: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_left_5: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_right_1: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_right_2: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_right_3: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_right_4: {kind: continuous, params: {p: [-1.0, 1.0]}}
    shoot_right_5: {kind: continuous, params: {p: [-1.0, 1.0]}}
