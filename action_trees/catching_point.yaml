# Catching Point (Fan et al. 2019): move a constant distance in a direction, or try to catch.
name: catching_point
root:
  kind: discrete
  name: action
  options:
    move: {kind: continuous, params: {direction: [-3.141592653589793, 3.141592653589793]}, periodic: [direction]}
    catch: null
