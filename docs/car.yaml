# a product node: a car steers, throttles and shifts gear at once, or parks
name: car
root:
  kind: discrete
  options:
    drive:
      kind: product
      space: dict
      children:
        steer: {kind: continuous, params: {angle: [-1.0, 1.0]}}
        throttle: {kind: continuous, params: {power: [0.0, 1.0]}}
        gear: {kind: discrete, options: {first: null, second: null, reverse: null}}
    park: null
