# Robot Soccer Goal (Masson et al. 2016; cycraig/gym-goal): kick the ball forward, shoot past the keeper.
name: goal
root:
  kind: discrete
  name: action
  options:
    kick_to: {kind: continuous, params: {x: [0.0, 40.0], y: [-15.0, 15.0]}}
    shoot_goal_left: {kind: continuous, params: {y: [-7.01, 7.01]}}
    shoot_goal_right: {kind: continuous, params: {y: [-7.01, 7.01]}}
