# HyAR's Hard Goal (Li et al. 2022): Goal with each shot split into five, each confined to a band of the
# goal mouth; p in [-1, 1] is mapped into its band (see hierac_envs.goal.HardGoalEnv).
name: hard_goal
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
