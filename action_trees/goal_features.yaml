# GoalFeatures-v0's tree, goal.yaml's: the same env with the three features that MP-DQN and HyAR
# add to the state for their agents (hierac_envs.goal.added_features).
name: goal_features
root:
  kind: discrete
  name: action
  options:
    kick_to: {kind: continuous, params: {x: [0.0, 40.0], y: [-15.0, 15.0]}}
    shoot_goal_left: {kind: continuous, params: {y: [-7.01, 7.01]}}
    shoot_goal_right: {kind: continuous, params: {y: [-7.01, 7.01]}}
