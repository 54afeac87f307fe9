# Hard Move, n = 4 (HyAR, Li et al. 2022): one option per on/off combination of the
# actuators, each with its own force (hierac_envs.hard_move); written by flat_tree_yaml.
name: hard_move
root:
  kind: discrete
  name: action
  options:
    on_0000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_0111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_1111: {kind: continuous, params: {force: [-1.0, 1.0]}}
