# Hard Move, n = 10, factored: every actuator at once switches off, or on with its own
# force (hierac_envs.hard_move.HardMoveFactoredEnv); written by factored_tree_yaml.
name: hard_move_factored_10
root:
  kind: product
  name: actuators
  children:
    actuator_0:
      kind: discrete
      name: actuator_0
      options: {idle: null, push: {kind: continuous, name: force_0, params: {force: [-1.0, 1.0]}}}
    actuator_1:
      kind: discrete
      name: actuator_1
      options: {idle: null, push: {kind: continuous, name: force_1, params: {force: [-1.0, 1.0]}}}
    actuator_2:
      kind: discrete
      name: actuator_2
      options: {idle: null, push: {kind: continuous, name: force_2, params: {force: [-1.0, 1.0]}}}
    actuator_3:
      kind: discrete
      name: actuator_3
      options: {idle: null, push: {kind: continuous, name: force_3, params: {force: [-1.0, 1.0]}}}
    actuator_4:
      kind: discrete
      name: actuator_4
      options: {idle: null, push: {kind: continuous, name: force_4, params: {force: [-1.0, 1.0]}}}
    actuator_5:
      kind: discrete
      name: actuator_5
      options: {idle: null, push: {kind: continuous, name: force_5, params: {force: [-1.0, 1.0]}}}
    actuator_6:
      kind: discrete
      name: actuator_6
      options: {idle: null, push: {kind: continuous, name: force_6, params: {force: [-1.0, 1.0]}}}
    actuator_7:
      kind: discrete
      name: actuator_7
      options: {idle: null, push: {kind: continuous, name: force_7, params: {force: [-1.0, 1.0]}}}
    actuator_8:
      kind: discrete
      name: actuator_8
      options: {idle: null, push: {kind: continuous, name: force_8, params: {force: [-1.0, 1.0]}}}
    actuator_9:
      kind: discrete
      name: actuator_9
      options: {idle: null, push: {kind: continuous, name: force_9, params: {force: [-1.0, 1.0]}}}
