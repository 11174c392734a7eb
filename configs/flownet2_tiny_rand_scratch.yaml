# A tiny FlowNet2-CSS prior of another rendered style than the demo streets': trained from scratch
# on randomized-look renders only (the four motion kinds of flownet2_tiny_synth.yaml, each sequence
# with its own sun, sky, materials, camera and sensor; half of them grey), with the committed prior's
# schedule. Nothing of the plain look the demo streets are rendered in is in its pairs
# (configs/reproduce/prior_style.yaml compares CL-VO on either prior).
#   clvo synth --preset flow --look randomized --seed 1100 --out runs/synth-flow-rand --workers 2
#   clvo synth --preset flow-walk --look randomized --seed 1200 --out runs/synth-flow-walk-rand --workers 2
#   clvo synth --preset flow-street --look randomized --seed 1300 --out runs/synth-flow-street-rand --workers 2
#   clvo synth --preset flow-corridor --look randomized --seed 1400 --out runs/synth-flow-corridor-rand --workers 2
#   clvo pretrain-flow --config configs/flownet2_tiny_rand_scratch.yaml
size: tiny
sets:
  - root: runs/synth-flow-rand
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-walk-rand
    train: ["00", "01", "02"]
    val: ["03"]
  - root: runs/synth-flow-street-rand
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-corridor-rand
    train: ["00", "01", "02"]
    val: ["03"]
stages:
  - {name: C, steps: 12000, lr: 3.0e-4}
  - {name: CS, steps: 6000, lr: 3.0e-4}
  - {name: CSS, steps: 9000, lr: 3.0e-4}
batch_size: 8
val_every: 500
val_pairs: 300
half: true
out: runs/flownet2_tiny_rand_scratch
