# Moving (Fan et al. 2019; dynamics of gym-hybrid Moving-v0): reach the target area and stop in it.
name: moving
root:
  kind: discrete
  name: action
  options:
    accelerate: {kind: continuous, params: {power: [0.0, 1.0]}}
    turn: {kind: continuous, params: {direction: [-1.0, 1.0]}}
    brake: null
