# Three-level Football: move or play the ball; the ball branch is masked while the ball is not kickable.
name: football_3level
root:
  kind: discrete
  name: action
  options:
    move:
      kind: discrete
      options:
        dash: {kind: continuous, params: {power: [0.0, 100.0], direction: [-180.0, 180.0]}, periodic: [direction]}
        turn: {kind: continuous, params: {direction: [-180.0, 180.0]}, periodic: [direction]}
    ball:
      kind: discrete
      options:
        kick: {kind: continuous, params: {power: [0.0, 100.0], direction: [-180.0, 180.0]}, periodic: [direction]}
        shoot:
          kind: discrete
          options: {left: null, centre: null, right: null}
