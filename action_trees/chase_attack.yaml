# Chase and Attack (Fan et al. 2019): chase a rule-based runner and attack it three times.
name: chase_attack
root:
  kind: discrete
  name: action
  options:
    rush: {kind: continuous, params: {direction: [-3.141592653589793, 3.141592653589793]}, periodic: [direction]}
    attack: {kind: continuous, params: {direction: [-3.141592653589793, 3.141592653589793]}, periodic: [direction]}
