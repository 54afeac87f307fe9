# Platform (Masson et al. 2016; cycraig/gym-platform): run, hop and leap across three platforms past two enemies.
name: platform
root:
  kind: discrete
  name: action
  options:
    run: {kind: continuous, params: {power: [0.0, 30.0]}}
    hop: {kind: continuous, params: {dx: [0.0, 720.0]}}
    leap: {kind: continuous, params: {dx: [0.0, 430.0]}}
