# Sliding-v0's tree, moving.yaml's (gym-hybrid's Sliding-v0: Moving with an agent that slides along its
# velocity): reach the target area and stop in it.
name: sliding
root:
  kind: discrete
  name: action
  options:
    accelerate: {kind: continuous, params: {power: [0.0, 1.0]}}
    turn: {kind: continuous, params: {direction: [-1.0, 1.0]}}
    brake: null
