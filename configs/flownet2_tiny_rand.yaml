# The tiny FlowNet2-CSS prior fine-tuned on randomized-look renders (issue: a prior that holds across
# speeds and appearance): starts from weights/flownet2css_tiny_synth.pth.tar, a quarter of its
# schedule, the randomized look on the same four motion kinds, FlowNet2's photometric augmentation.
#   clvo synth --preset flow --look randomized --seed 1100 --out runs/synth-flow-rand --workers 2
#   clvo synth --preset flow-walk --look randomized --seed 1200 --out runs/synth-flow-walk-rand --workers 2
#   clvo synth --preset flow-street --look randomized --seed 1300 --out runs/synth-flow-street-rand --workers 2
#   clvo synth --preset flow-corridor --look randomized --seed 1400 --out runs/synth-flow-corridor-rand --workers 2
#   clvo pretrain-flow --config configs/flownet2_tiny_rand.yaml
size: tiny
init: weights/flownet2css_tiny_synth.pth.tar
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
  - {name: C, steps: 3000, lr: 1.0e-4}
  - {name: CS, steps: 1500, lr: 1.0e-4}
  - {name: CSS, steps: 2250, lr: 1.0e-4}
batch_size: 8
val_every: 500
val_pairs: 300
half: true
out: runs/flownet2_tiny_rand
