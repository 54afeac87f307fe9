# Half Field Football (Fan et al. 2019): HFO-style actions, angles in degrees relative to the body.
name: half_field_football
root:
  kind: discrete
  name: action
  options:
    dash: {kind: continuous, params: {power: [0.0, 100.0], direction: [-180.0, 180.0]}, periodic: [direction]}
    turn: {kind: continuous, params: {direction: [-180.0, 180.0]}, periodic: [direction]}
    kick: {kind: continuous, params: {power: [0.0, 100.0], direction: [-180.0, 180.0]}, periodic: [direction]}
