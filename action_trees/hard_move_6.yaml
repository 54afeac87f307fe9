# Hard Move, n = 6 (HyAR, Li et al. 2022): one option per on/off combination of the
# actuators, each with its own force (hierac_envs.hard_move); written by flat_tree_yaml.
name: hard_move_6
root:
  kind: discrete
  name: action
  options:
    on_000000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_000111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_001111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_010111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_011111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_100111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_101111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_110111: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111000: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111001: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111010: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111011: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111100: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111101: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111110: {kind: continuous, params: {force: [-1.0, 1.0]}}
    on_111111: {kind: continuous, params: {force: [-1.0, 1.0]}}
